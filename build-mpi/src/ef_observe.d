build-mpi/src/ef_observe.o: src/ef_observe.c src/ef_observe.h \
 model/ef_err.h model/ef_pack.h model/ef_system.h model/ef_domain.h \
 model/ef_err.h model/ef_flow.h model/ef_domain.h
src/ef_observe.h:
model/ef_err.h:
model/ef_pack.h:
model/ef_system.h:
model/ef_domain.h:
model/ef_err.h:
model/ef_flow.h:
model/ef_domain.h:
