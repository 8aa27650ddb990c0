build-mpi/solvers/ef_sun.o: solvers/ef_sun.c solvers/ef_sun.h \
 model/ef_err.h model/ef_system.h model/ef_domain.h model/ef_err.h \
 model/ef_flow.h solvers/ef_nvec.h
solvers/ef_sun.h:
model/ef_err.h:
model/ef_system.h:
model/ef_domain.h:
model/ef_err.h:
model/ef_flow.h:
solvers/ef_nvec.h:
