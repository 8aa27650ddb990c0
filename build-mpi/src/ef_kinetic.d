build-mpi/src/ef_kinetic.o: src/ef_kinetic.c src/ef_kinetic.h \
 src/ef_case.h model/ef_err.h model/ef_flow.h model/ef_err.h \
 solvers/ef_sim.h model/ef_domain.h solvers/ef_solver.h model/ef_pack.h \
 model/ef_system.h model/ef_domain.h model/ef_flow.h model/ef_clock.h \
 model/ef_kin.h solvers/ef_kinsolve.h src/ef_output.h model/ef_shape.h
src/ef_kinetic.h:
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
model/ef_clock.h:
model/ef_kin.h:
solvers/ef_kinsolve.h:
src/ef_output.h:
model/ef_shape.h:
