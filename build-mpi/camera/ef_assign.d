build-mpi/camera/ef_assign.o: camera/ef_assign.c camera/ef_assign.h
camera/ef_assign.h:
