build-mpi/src/ef_run.o: src/ef_run.c src/ef_run.h src/ef_case.h \
 model/ef_err.h model/ef_flow.h model/ef_err.h solvers/ef_sim.h \
 model/ef_domain.h solvers/ef_solver.h model/ef_pack.h model/ef_system.h \
 model/ef_domain.h model/ef_flow.h src/ef_checkpoint.h model/ef_clock.h \
 src/ef_observe.h src/ef_output.h src/ef_pool.h model/ef_shape.h \
 src/ef_version.h
src/ef_run.h:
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
src/ef_checkpoint.h:
model/ef_clock.h:
src/ef_observe.h:
src/ef_output.h:
src/ef_pool.h:
model/ef_shape.h:
src/ef_version.h:
