build-mpi/model/ef_shape.o: model/ef_shape.c model/ef_shape.h
model/ef_shape.h:
