build-mpi/camera/ef_render.o: camera/ef_render.c camera/ef_render.h
camera/ef_render.h:
