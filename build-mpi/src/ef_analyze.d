build-mpi/src/ef_analyze.o: src/ef_analyze.c src/ef_analyze.h \
 model/ef_err.h src/ef_case.h model/ef_flow.h model/ef_err.h \
 solvers/ef_sim.h model/ef_domain.h solvers/ef_solver.h model/ef_pack.h \
 model/ef_system.h model/ef_domain.h model/ef_flow.h src/ef_frames.h \
 src/ef_motion.h src/ef_tracks.h src/ef_observe.h src/ef_output.h \
 src/ef_reference.h
src/ef_analyze.h:
model/ef_err.h:
src/ef_case.h:
model/ef_flow.h:
model/ef_err.h:
solvers/ef_sim.h:
model/ef_domain.h:
solvers/ef_solver.h:
model/ef_pack.h:
model/ef_system.h:
model/ef_domain.h:
model/ef_flow.h:
src/ef_frames.h:
src/ef_motion.h:
src/ef_tracks.h:
src/ef_observe.h:
src/ef_output.h:
src/ef_reference.h:
