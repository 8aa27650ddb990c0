build-mpi/camera/ef_film.o: camera/ef_film.c camera/ef_image.h \
 model/ef_err.h
camera/ef_image.h:
model/ef_err.h:
