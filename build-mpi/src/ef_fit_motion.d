build-mpi/src/ef_fit_motion.o: src/ef_fit_motion.c src/ef_fit_motion.h \
 src/ef_case.h model/ef_err.h model/ef_flow.h model/ef_err.h \
 solvers/ef_sim.h model/ef_domain.h solvers/ef_solver.h model/ef_pack.h \
 model/ef_system.h model/ef_domain.h model/ef_flow.h src/ef_fit.h \
 src/ef_observe.h src/ef_synlik.h src/ef_motion.h src/ef_tracks.h
src/ef_fit_motion.h:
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
src/ef_fit.h:
src/ef_observe.h:
src/ef_synlik.h:
src/ef_motion.h:
src/ef_tracks.h:
