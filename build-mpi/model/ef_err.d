build-mpi/model/ef_err.o: model/ef_err.c model/ef_err.h
model/ef_err.h:
