build-mpi/camera/ef_track.o: camera/ef_track.c camera/ef_track.h \
 camera/ef_assign.h
camera/ef_track.h:
camera/ef_assign.h:
