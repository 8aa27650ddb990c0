build-mpi/model/ef_cells.o: model/ef_cells.c model/ef_cells.h \
 model/ef_err.h
model/ef_cells.h:
model/ef_err.h:
