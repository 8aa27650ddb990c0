build-mpi/model/ef_names.o: model/ef_names.c model/ef_names.h
model/ef_names.h:
