build-mpi/model/ef_kin.o: model/ef_kin.c model/ef_kin.h model/ef_err.h
model/ef_kin.h:
model/ef_err.h:
