build-mpi/src/ef_synlik.o: src/ef_synlik.c src/ef_synlik.h \
 src/ef_motion.h model/ef_domain.h model/ef_err.h model/ef_err.h \
 model/ef_flow.h src/ef_tracks.h
src/ef_synlik.h:
src/ef_motion.h:
model/ef_domain.h:
model/ef_err.h:
model/ef_err.h:
model/ef_flow.h:
src/ef_tracks.h:
