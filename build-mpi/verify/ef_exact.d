build-mpi/verify/ef_exact.o: verify/ef_exact.c verify/ef_exact.h
verify/ef_exact.h:
