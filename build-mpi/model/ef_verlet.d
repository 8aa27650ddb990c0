build-mpi/model/ef_verlet.o: model/ef_verlet.c model/ef_verlet.h \
 model/ef_cells.h model/ef_err.h model/ef_domain.h model/ef_par.h
model/ef_verlet.h:
model/ef_cells.h:
model/ef_err.h:
model/ef_domain.h:
model/ef_par.h:
