build-mpi/solvers/ef_stoch.o: solvers/ef_stoch.c model/ef_par.h \
 model/ef_rng.h solvers/ef_solver.h model/ef_pack.h model/ef_err.h \
 model/ef_system.h model/ef_domain.h model/ef_err.h model/ef_flow.h \
 solvers/ef_sun.h
model/ef_par.h:
model/ef_rng.h:
solvers/ef_solver.h:
model/ef_pack.h:
model/ef_err.h:
model/ef_system.h:
model/ef_domain.h:
model/ef_err.h:
model/ef_flow.h:
solvers/ef_sun.h:
