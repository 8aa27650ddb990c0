build-mpi/model/ef_flow.o: model/ef_flow.c model/ef_flow.h model/ef_err.h \
 model/ef_names.h
model/ef_flow.h:
model/ef_err.h:
model/ef_names.h:
