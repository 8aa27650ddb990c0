build-mpi/src/ef_case.o: src/ef_case.c src/ef_case.h model/ef_err.h \
 model/ef_flow.h model/ef_err.h solvers/ef_sim.h model/ef_domain.h \
 solvers/ef_solver.h model/ef_pack.h model/ef_system.h model/ef_domain.h \
 model/ef_flow.h model/ef_names.h src/ef_output.h solvers/ef_solver.h
src/ef_case.h:
model/ef_err.h:
model/ef_flow.h:
model/ef_err.h:
solvers/ef_sim.h:
model/ef_domain.h:
solvers/ef_solver.h:
model/ef_pack.h:
model/ef_system.h:
model/ef_domain.h:
model/ef_flow.h:
model/ef_names.h:
src/ef_output.h:
solvers/ef_solver.h:
