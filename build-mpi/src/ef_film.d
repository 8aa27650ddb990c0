build-mpi/src/ef_film.o: src/ef_film.c src/ef_film.h model/ef_err.h \
 camera/ef_camera.h src/ef_case.h model/ef_flow.h model/ef_err.h \
 solvers/ef_sim.h model/ef_domain.h solvers/ef_solver.h model/ef_pack.h \
 model/ef_system.h model/ef_domain.h model/ef_flow.h camera/ef_detect.h \
 src/ef_frames.h camera/ef_image.h src/ef_output.h camera/ef_render.h \
 src/ef_reference.h src/ef_observe.h model/ef_rng.h camera/ef_track.h \
 src/ef_version.h
src/ef_film.h:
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
camera/ef_detect.h:
src/ef_frames.h:
camera/ef_image.h:
src/ef_output.h:
camera/ef_render.h:
src/ef_reference.h:
src/ef_observe.h:
model/ef_rng.h:
camera/ef_track.h:
src/ef_version.h:
