build-mpi/model/ef_rng.o: model/ef_rng.c model/ef_rng.h
model/ef_rng.h:
