build-mpi/model/ef_init.o: model/ef_init.c model/ef_init.h \
 model/ef_domain.h model/ef_err.h model/ef_system.h model/ef_flow.h \
 model/ef_potential.h model/ef_rng.h
model/ef_init.h:
model/ef_domain.h:
model/ef_err.h:
model/ef_system.h:
model/ef_flow.h:
model/ef_potential.h:
model/ef_rng.h:
