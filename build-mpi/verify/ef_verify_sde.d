build-mpi/verify/ef_verify_sde.o: verify/ef_verify_sde.c model/ef_clock.h \
 model/ef_flow.h model/ef_err.h model/ef_rng.h verify/ef_conv.h \
 model/ef_err.h solvers/ef_solver.h model/ef_pack.h model/ef_system.h \
 model/ef_domain.h model/ef_flow.h solvers/ef_sim.h model/ef_domain.h \
 solvers/ef_solver.h verify/ef_study.h verify/ef_verify_sde.h
model/ef_clock.h:
model/ef_flow.h:
model/ef_err.h:
model/ef_rng.h:
verify/ef_conv.h:
model/ef_err.h:
solvers/ef_solver.h:
model/ef_pack.h:
model/ef_system.h:
model/ef_domain.h:
model/ef_flow.h:
solvers/ef_sim.h:
model/ef_domain.h:
solvers/ef_solver.h:
verify/ef_study.h:
verify/ef_verify_sde.h:
