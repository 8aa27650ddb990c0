build-mpi/model/ef_domain.o: model/ef_domain.c model/ef_domain.h \
 model/ef_err.h model/ef_names.h
model/ef_domain.h:
model/ef_err.h:
model/ef_names.h:
