build-mpi/src/ef_csv.o: src/ef_csv.c src/ef_csv.h
src/ef_csv.h:
