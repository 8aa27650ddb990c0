build-mpi/camera/ef_image.o: camera/ef_image.c camera/ef_image.h \
 model/ef_err.h
camera/ef_image.h:
model/ef_err.h:
