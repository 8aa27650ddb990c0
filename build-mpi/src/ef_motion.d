build-mpi/src/ef_motion.o: src/ef_motion.c src/ef_motion.h \
 model/ef_domain.h model/ef_err.h model/ef_err.h model/ef_flow.h \
 src/ef_tracks.h
src/ef_motion.h:
model/ef_domain.h:
model/ef_err.h:
model/ef_err.h:
model/ef_flow.h:
src/ef_tracks.h:
