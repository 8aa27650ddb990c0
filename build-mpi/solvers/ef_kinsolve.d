build-mpi/solvers/ef_kinsolve.o: solvers/ef_kinsolve.c \
 solvers/ef_kinsolve.h model/ef_err.h model/ef_kin.h model/ef_err.h
solvers/ef_kinsolve.h:
model/ef_err.h:
model/ef_kin.h:
model/ef_err.h:
