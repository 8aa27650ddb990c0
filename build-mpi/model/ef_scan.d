build-mpi/model/ef_scan.o: model/ef_scan.c model/ef_scan.h model/ef_err.h
model/ef_scan.h:
model/ef_err.h:
