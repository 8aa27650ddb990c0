build-mpi/src/ef_frames.o: src/ef_frames.c src/ef_frames.h model/ef_err.h \
 src/ef_h5frames.h
src/ef_frames.h:
model/ef_err.h:
src/ef_h5frames.h:
