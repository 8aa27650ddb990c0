build-mpi/src/main.o: src/main.c src/ef_analyze.h model/ef_err.h \
 camera/ef_camera.h src/ef_case.h model/ef_flow.h model/ef_err.h \
 solvers/ef_sim.h model/ef_domain.h solvers/ef_solver.h model/ef_pack.h \
 model/ef_system.h model/ef_domain.h model/ef_flow.h src/ef_film.h \
 src/ef_fit.h src/ef_observe.h src/ef_synlik.h src/ef_motion.h \
 src/ef_tracks.h src/ef_flowinfo.h src/ef_output.h src/ef_params.h \
 src/ef_kinetic.h src/ef_mpi.h src/ef_run.h verify/ef_verify.h \
 verify/ef_conv.h solvers/ef_solver.h verify/ef_verify_sde.h \
 src/ef_version.h
src/ef_analyze.h:
model/ef_err.h:
camera/ef_camera.h:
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
src/ef_film.h:
src/ef_fit.h:
src/ef_observe.h:
src/ef_synlik.h:
src/ef_motion.h:
src/ef_tracks.h:
src/ef_flowinfo.h:
src/ef_output.h:
src/ef_params.h:
src/ef_kinetic.h:
src/ef_mpi.h:
src/ef_run.h:
verify/ef_verify.h:
verify/ef_conv.h:
solvers/ef_solver.h:
verify/ef_verify_sde.h:
src/ef_version.h:
