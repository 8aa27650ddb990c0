build-mpi/solvers/ef_nvec.o: solvers/ef_nvec.c solvers/ef_nvec.h \
 model/ef_par.h
solvers/ef_nvec.h:
model/ef_par.h:
