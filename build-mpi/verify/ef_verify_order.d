build-mpi/verify/ef_verify_order.o: verify/ef_verify_order.c \
 verify/ef_verify_order.h verify/ef_conv.h model/ef_err.h \
 solvers/ef_solver.h model/ef_pack.h model/ef_system.h model/ef_domain.h \
 model/ef_err.h model/ef_flow.h verify/ef_exact.h verify/ef_study.h \
 model/ef_domain.h model/ef_flow.h solvers/ef_sim.h solvers/ef_solver.h
verify/ef_verify_order.h:
verify/ef_conv.h:
model/ef_err.h:
solvers/ef_solver.h:
model/ef_pack.h:
model/ef_system.h:
model/ef_domain.h:
model/ef_err.h:
model/ef_flow.h:
verify/ef_exact.h:
verify/ef_study.h:
model/ef_domain.h:
model/ef_flow.h:
solvers/ef_sim.h:
solvers/ef_solver.h:
