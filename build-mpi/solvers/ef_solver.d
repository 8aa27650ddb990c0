build-mpi/solvers/ef_solver.o: solvers/ef_solver.c solvers/ef_solver.h \
 model/ef_pack.h model/ef_err.h model/ef_system.h model/ef_domain.h \
 model/ef_err.h model/ef_flow.h model/ef_names.h
solvers/ef_solver.h:
model/ef_pack.h:
model/ef_err.h:
model/ef_system.h:
model/ef_domain.h:
model/ef_err.h:
model/ef_flow.h:
model/ef_names.h:
