build-mpi/verify/ef_verify_model.o: verify/ef_verify_model.c \
 verify/ef_verify_model.h verify/ef_conv.h model/ef_err.h \
 solvers/ef_solver.h model/ef_pack.h model/ef_system.h model/ef_domain.h \
 model/ef_err.h model/ef_flow.h verify/ef_exact.h model/ef_potential.h \
 model/ef_shape.h verify/ef_study.h model/ef_domain.h model/ef_flow.h \
 solvers/ef_sim.h solvers/ef_solver.h
verify/ef_verify_model.h:
verify/ef_conv.h:
model/ef_err.h:
solvers/ef_solver.h:
model/ef_pack.h:
model/ef_system.h:
model/ef_domain.h:
model/ef_err.h:
model/ef_flow.h:
verify/ef_exact.h:
model/ef_potential.h:
model/ef_shape.h:
verify/ef_study.h:
model/ef_domain.h:
model/ef_flow.h:
solvers/ef_sim.h:
solvers/ef_solver.h:
