build-mpi/src/ef_tracks.o: src/ef_tracks.c src/ef_tracks.h model/ef_err.h \
 src/ef_csv.h src/ef_h5frames.h src/ef_frames.h
src/ef_tracks.h:
model/ef_err.h:
src/ef_csv.h:
src/ef_h5frames.h:
src/ef_frames.h:
