build-mpi/model/ef_pack.o: model/ef_pack.c model/ef_pack.h
model/ef_pack.h:
