build-mpi/src/ef_pool.o: src/ef_pool.c src/ef_pool.h
src/ef_pool.h:
