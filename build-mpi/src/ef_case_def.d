build-mpi/src/ef_case_def.o: src/ef_case_def.c src/ef_case.h \
 model/ef_err.h model/ef_flow.h model/ef_err.h solvers/ef_sim.h \
 model/ef_domain.h solvers/ef_solver.h model/ef_pack.h model/ef_system.h \
 model/ef_domain.h model/ef_flow.h model/ef_init.h model/ef_system.h \
 src/ef_motion.h src/ef_tracks.h model/ef_shape.h solvers/ef_solver.h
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
model/ef_init.h:
model/ef_system.h:
src/ef_motion.h:
src/ef_tracks.h:
model/ef_shape.h:
solvers/ef_solver.h:
