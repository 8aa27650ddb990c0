build-mpi/solvers/ef_sim.o: solvers/ef_sim.c solvers/ef_sim.h \
 model/ef_domain.h model/ef_err.h model/ef_err.h model/ef_flow.h \
 solvers/ef_solver.h model/ef_pack.h model/ef_system.h model/ef_domain.h \
 model/ef_flow.h model/ef_init.h model/ef_system.h
solvers/ef_sim.h:
model/ef_domain.h:
model/ef_err.h:
model/ef_err.h:
model/ef_flow.h:
solvers/ef_solver.h:
model/ef_pack.h:
model/ef_system.h:
model/ef_domain.h:
model/ef_flow.h:
model/ef_init.h:
model/ef_system.h:
