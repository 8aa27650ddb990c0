build-mpi/src/ef_params.o: src/ef_params.c src/ef_params.h src/ef_case.h \
 model/ef_err.h model/ef_flow.h model/ef_err.h solvers/ef_sim.h \
 model/ef_domain.h solvers/ef_solver.h model/ef_pack.h model/ef_system.h \
 model/ef_domain.h model/ef_flow.h model/ef_shape.h
src/ef_params.h:
src/ef_case.h:
model/ef_err.h:
model/ef_flow.h:
model/ef_err.h:
solvers/ef_sim.h:
model/ef_domain.h:
solvers/ef_solver.h:
model/ef_pack.h:
model/ef_system.h:
model/ef_domain.h:
model/ef_flow.h:
model/ef_shape.h:
