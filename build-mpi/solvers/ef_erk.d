build-mpi/solvers/ef_erk.o: solvers/ef_erk.c solvers/ef_solver.h \
 model/ef_pack.h model/ef_err.h model/ef_system.h model/ef_domain.h \
 model/ef_err.h model/ef_flow.h solvers/ef_sun.h
solvers/ef_solver.h:
model/ef_pack.h:
model/ef_err.h:
model/ef_system.h:
model/ef_domain.h:
model/ef_err.h:
model/ef_flow.h:
solvers/ef_sun.h:
