build-mpi/verify/ef_study.o: verify/ef_study.c verify/ef_study.h \
 model/ef_domain.h model/ef_err.h model/ef_err.h model/ef_flow.h \
 solvers/ef_sim.h solvers/ef_solver.h model/ef_pack.h model/ef_system.h \
 model/ef_domain.h model/ef_flow.h solvers/ef_solver.h
verify/ef_study.h:
model/ef_domain.h:
model/ef_err.h:
model/ef_err.h:
model/ef_flow.h:
solvers/ef_sim.h:
solvers/ef_solver.h:
model/ef_pack.h:
model/ef_system.h:
model/ef_domain.h:
model/ef_flow.h:
solvers/ef_solver.h:
