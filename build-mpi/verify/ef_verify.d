build-mpi/verify/ef_verify.o: verify/ef_verify.c verify/ef_verify.h \
 verify/ef_conv.h model/ef_err.h solvers/ef_solver.h model/ef_pack.h \
 model/ef_system.h model/ef_domain.h model/ef_err.h model/ef_flow.h \
 verify/ef_verify_sde.h model/ef_shape.h verify/ef_verify_model.h \
 verify/ef_verify_order.h verify/ef_verify_periodic.h \
 verify/ef_verify_stability.h
verify/ef_verify.h:
verify/ef_conv.h:
model/ef_err.h:
solvers/ef_solver.h:
model/ef_pack.h:
model/ef_system.h:
model/ef_domain.h:
model/ef_err.h:
model/ef_flow.h:
verify/ef_verify_sde.h:
model/ef_shape.h:
verify/ef_verify_model.h:
verify/ef_verify_order.h:
verify/ef_verify_periodic.h:
verify/ef_verify_stability.h:
