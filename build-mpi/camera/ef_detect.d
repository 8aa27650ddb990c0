build-mpi/camera/ef_detect.o: camera/ef_detect.c camera/ef_detect.h
camera/ef_detect.h:
