build-mpi/model/ef_field.o: model/ef_field.c model/ef_field.h \
 model/ef_err.h model/ef_scan.h
model/ef_field.h:
model/ef_err.h:
model/ef_scan.h:
