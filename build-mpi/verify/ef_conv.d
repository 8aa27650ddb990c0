build-mpi/verify/ef_conv.o: verify/ef_conv.c verify/ef_conv.h \
 model/ef_err.h solvers/ef_solver.h model/ef_pack.h model/ef_system.h \
 model/ef_domain.h model/ef_err.h model/ef_flow.h
verify/ef_conv.h:
model/ef_err.h:
solvers/ef_solver.h:
model/ef_pack.h:
model/ef_system.h:
model/ef_domain.h:
model/ef_err.h:
model/ef_flow.h:
