build-mpi/model/ef_flow_grid.o: model/ef_flow_grid.c model/ef_flow.h \
 model/ef_err.h model/ef_field.h model/ef_scan.h
model/ef_flow.h:
model/ef_err.h:
model/ef_field.h:
model/ef_scan.h:
