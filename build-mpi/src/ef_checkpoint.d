build-mpi/src/ef_checkpoint.o: src/ef_checkpoint.c src/ef_checkpoint.h \
 model/ef_err.h model/ef_pack.h src/ef_version.h
src/ef_checkpoint.h:
model/ef_err.h:
model/ef_pack.h:
src/ef_version.h:
