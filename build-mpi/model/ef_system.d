build-mpi/model/ef_system.o: model/ef_system.c model/ef_system.h \
 model/ef_domain.h model/ef_err.h model/ef_flow.h model/ef_clock.h \
 model/ef_par.h model/ef_potential.h model/ef_shape.h model/ef_verlet.h \
 model/ef_cells.h
model/ef_system.h:
model/ef_domain.h:
model/ef_err.h:
model/ef_flow.h:
model/ef_clock.h:
model/ef_par.h:
model/ef_potential.h:
model/ef_shape.h:
model/ef_verlet.h:
model/ef_cells.h:
