build-mpi/src/ef_output.o: src/ef_output.c src/ef_output.h model/ef_err.h \
 model/ef_pack.h model/ef_system.h model/ef_domain.h model/ef_err.h \
 model/ef_flow.h src/ef_h5frames.h src/ef_frames.h
src/ef_output.h:
model/ef_err.h:
model/ef_pack.h:
model/ef_system.h:
model/ef_domain.h:
model/ef_err.h:
model/ef_flow.h:
src/ef_h5frames.h:
src/ef_frames.h:
