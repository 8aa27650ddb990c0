build-mpi/camera/ef_camera.o: camera/ef_camera.c camera/ef_camera.h \
 model/ef_err.h
camera/ef_camera.h:
model/ef_err.h:
