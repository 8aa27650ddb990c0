build-mpi/src/ef_reference.o: src/ef_reference.c src/ef_reference.h \
 model/ef_domain.h model/ef_err.h model/ef_err.h src/ef_observe.h \
 model/ef_pack.h model/ef_system.h model/ef_domain.h model/ef_flow.h \
 src/ef_csv.h
src/ef_reference.h:
model/ef_domain.h:
model/ef_err.h:
model/ef_err.h:
src/ef_observe.h:
model/ef_pack.h:
model/ef_system.h:
model/ef_domain.h:
model/ef_flow.h:
src/ef_csv.h:
