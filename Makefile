# ellipflow — plain makefile.  Settings first; `make help` lists targets.
#
#   make          build bin/ellipflow (and the tests)
#   make run      install missing Debian packages (as root), build, run the paper's channel
#                 case, the (gammabar, B) fit against the shipped reference, the figures
#   make test     the same set-up, then the whole test suite, normal and ASan+UBSan builds
#   make test-long  the long calibration tests (CI runs them after make test)
#   make mutate   apply each deliberate break of tests/mutations.txt: the suite must fail on all
#   make bench    benchmarks, written to bench/results.md, bench/camera.md, bench/fit.md,
#                 bench/scale.md, bench/mpi.md, bench/decomp.md and bench/lammps.md
#   make mpi      bin/ellipflow-mpi: fits, sweeps and one run cut into slabs over MPI ranks (mpirun -np K)
#   make kinetic  the kinetic model of the paper's channel (frames averaged, 0.25 cm, 18 angles) and its
#                 histogram and density figures beside make run's particles, in out/channel_kinetic
#   make verify   the verification tables (ellipflow verify)
#   make flow     rerun the channel CFD (OpenFOAM) and re-export cases/channel/flow.vtk
#   make plot-flow  the channel's flow field as out/channel/flow.png
#   make fuzz     libFuzzer on every reader a user can feed (FUZZ_SECONDS a target, default 60)

CC       ?= cc
OPT      ?= -O2 -g
WARN      = -std=c11 -Wall -Wextra -Wpedantic -Wshadow -Wstrict-prototypes \
            -Wmissing-prototypes -Wpointer-arith -Wcast-qual -Wwrite-strings \
            -Wundef -Wformat=2 -Wvla
CPPFLAGS  = -D_DEFAULT_SOURCE -Imodel -Isolvers -Icamera -Iverify -Isrc
GSL_CFLAGS = $(shell pkg-config --cflags gsl 2>/dev/null)
GSL_LIBS   = $(shell pkg-config --libs gsl 2>/dev/null || echo -lgsl -lgslcblas -lm)
# SUNDIALS 6.4.1 on Debian has no pkg-config file.
SUNDIALS_LIBS = -lsundials_cvode -lsundials_arkode -lsundials_nvecserial \
                -lsundials_sunlinsolspgmr -lsundials_sunnonlinsolfixedpoint \
                -lsundials_sunnonlinsolnewton
# Camera films: libpng and libtiff linked; FFmpeg's libraries (their headers
# from libavformat-dev & co.) opened by camera/ef_film.c when a video is read.
CAMERA_PKGS = libpng libtiff-4
CAMERA_LIBS = $(shell pkg-config --libs $(CAMERA_PKGS) 2>/dev/null || echo -lpng16 -ltiff) -ldl
# Frames in HDF5 (format = hdf5): Debian's serial HDF5 (hdf5.pc may name the MPI one).
HDF5_CFLAGS = $(shell pkg-config --cflags hdf5-serial 2>/dev/null || echo -I/usr/include/hdf5/serial)
HDF5_LIBS   = $(shell pkg-config --libs hdf5-serial 2>/dev/null || echo -L/usr/lib/x86_64-linux-gnu/hdf5/serial -lhdf5)
# Threads inside a run: OpenMP (gcc's libgomp, part of Debian's gcc).
OPENMP    = -fopenmp
# The kinetic model's interaction convolution: FFTW.
FFTW_LIBS = $(shell pkg-config --libs fftw3 2>/dev/null || echo -lfftw3)
# The kinetic steady state's direct preconditioner: UMFPACK (SuiteSparse).
UMFPACK_LIBS = -lumfpack
LIBS      = $(SUNDIALS_LIBS) $(UMFPACK_LIBS) $(GSL_LIBS) $(CAMERA_LIBS) $(HDF5_LIBS) $(FFTW_LIBS) -linih -lm -pthread
SANITIZE  = -O1 -g -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all

BUILD    ?= build
CFLAGS   ?= $(OPT)
ALL_CFLAGS = $(CFLAGS) $(OPENMP) $(WARN) $(GSL_CFLAGS) $(HDF5_CFLAGS) -MMD -MP

# Layers, lowest first: model/ (the model, GSL only), solvers/ (the only
# place that includes SUNDIALS), camera/ (frames, detection, tracking, the
# synthetic camera; the only place that includes libpng, libtiff, FFmpeg),
# verify/ (the studies), src/ (the program).
MODEL_SRC = $(wildcard model/*.c)
MODEL_OBJ = $(patsubst %.c,$(BUILD)/%.o,$(MODEL_SRC))
LIB_SRC  = $(MODEL_SRC) $(wildcard solvers/*.c) $(wildcard camera/*.c) $(wildcard verify/*.c) \
           $(filter-out src/main.c,$(wildcard src/*.c))
LIB_OBJ  = $(patsubst %.c,$(BUILD)/%.o,$(LIB_SRC))
# Tests of the model alone link libefmodel.a with GSL and nothing else.
MODEL_TESTS = tests/test_field_readers.c tests/test_system.c
TEST_SRC = $(wildcard tests/test_*.c)
TEST_BIN = $(patsubst tests/%.c,$(BUILD)/tests/%,$(TEST_SRC))
MODEL_TEST_BIN = $(patsubst tests/%.c,$(BUILD)/tests/%,$(MODEL_TESTS))

.PHONY: all build deps run kinetic reference plot-flow test test-long check test-asan check-asan bench verify flow \
        valgrind mutate fuzz mpi clean help

all: build

build: $(BUILD)/ellipflow $(TEST_BIN)
ifeq ($(BUILD),build)
	@mkdir -p bin && cp $(BUILD)/ellipflow bin/.ellipflow.tmp && mv -f bin/.ellipflow.tmp bin/ellipflow
endif

$(BUILD)/%.o: %.c
	@mkdir -p $(dir $@)
	$(CC) $(CPPFLAGS) $(ALL_CFLAGS) -c $< -o $@

$(BUILD)/libefmodel.a: $(MODEL_OBJ)
	ar rcs $@ $^

$(BUILD)/libellipflow.a: $(LIB_OBJ)
	ar rcs $@ $^

# bench/scale.sh's vector operations: ef_nvec against SUNDIALS's own vectors
$(BUILD)/bench/nvec: bench/nvec.c $(BUILD)/libellipflow.a
	@mkdir -p $(dir $@)
	$(CC) $(CPPFLAGS) $(CFLAGS) $(OPENMP) $(WARN) $< $(BUILD)/libellipflow.a -lsundials_nvecopenmp $(LIBS) -o $@

$(BUILD)/ellipflow: $(BUILD)/src/main.o $(BUILD)/libellipflow.a
	$(CC) $(CFLAGS) $(OPENMP) $^ $(LIBS) -o $@

$(BUILD)/tests/%: $(BUILD)/tests/%.o $(BUILD)/libellipflow.a
	$(CC) $(CFLAGS) $(OPENMP) $^ -lcmocka $(LIBS) -o $@

$(MODEL_TEST_BIN): $(BUILD)/tests/%: $(BUILD)/tests/%.o $(BUILD)/libefmodel.a
	$(CC) $(CFLAGS) $(OPENMP) $^ -lcmocka $(GSL_LIBS) -lm -o $@

deps:
	@sh scripts/deps.sh all

# docs/kinetic.md: the reduction is far from the particles at the paper's
# parameters; this shows how far
KINETIC_SETS = --set kinetic.space=grid --set kinetic.frames=yes --set kinetic.dx=0.25 --set kinetic.angles=18 \
               --set kinetic.rtol=1e-6 --set kinetic.atol=1e-10
kinetic: deps
	@$(MAKE) --no-print-directory build
	bin/ellipflow kinetic cases/channel/channel.ini $(KINETIC_SETS) --out out/channel_kinetic
	@[ -e out/channel/histogram.csv ] || bin/ellipflow run cases/channel/channel.ini --out out/channel --quiet
	REF_LABEL="kinetic model" sh scripts/figures.sh histogram out/channel out/channel_kinetic/kinetic_histogram.csv \
	    out/channel_kinetic/kinetic_histogram.png
	sh scripts/figures.sh residence out/channel_kinetic out/channel_kinetic/kinetic_density.png

run: deps
	@$(MAKE) --no-print-directory build
	@sh scripts/paper.sh

# Regenerate the synthetic reference histogram of the channel case.
reference: build
	sh scripts/make_reference.sh

test: deps
	@$(MAKE) --no-print-directory build mpi
	@$(MAKE) --no-print-directory BUILD=build-asan CFLAGS="$(SANITIZE)" build
	@sh tests/run.sh build build-asan

# The long tier: calibration studies that run many fits (minutes).
test-long: deps
	@$(MAKE) --no-print-directory build
	@sh tests/run.sh --long build

check: build mpi
	@sh tests/run.sh build

# Every break of tests/mutations.txt must fail the suite (slow: a minute a break).
mutate: deps
	@sh scripts/mutate.sh

test-asan check-asan:
	@$(MAKE) --no-print-directory BUILD=build-asan CFLAGS="$(SANITIZE)" build
	@sh tests/run.sh build-asan

valgrind: build mpi
	@VALGRIND=1 sh tests/run.sh build

verify: build
	bin/ellipflow verify

# The MPI build (issue 12): bin/ellipflow-mpi, compiled by Open MPI's mpicc
# with EF_MPI; `mpirun -np K bin/ellipflow-mpi fit ...` shares a fit's runs,
# `mpirun -np K bin/ellipflow-mpi run ...` cuts one run into K slabs.
MPICC ?= mpicc
mpi: deps
	@command -v $(MPICC) >/dev/null || { echo "make mpi: $(MPICC) not found (Debian: libopenmpi-dev)" >&2; exit 1; }
	@$(MAKE) --no-print-directory BUILD=build-mpi CC=$(MPICC) CFLAGS="$(OPT) -DEF_MPI" build-mpi/ellipflow
	@mkdir -p bin && cp build-mpi/ellipflow bin/.ellipflow-mpi.tmp && mv -f bin/.ellipflow-mpi.tmp bin/ellipflow-mpi

bench: deps
	@$(MAKE) --no-print-directory build mpi $(BUILD)/bench/nvec
	@sh bench/run.sh
	@sh bench/camera.sh
	@sh bench/fit.sh
	@sh bench/kinetic.sh
	@sh bench/scale.sh
	@sh bench/mpi.sh
	@sh bench/decomp.sh
	@sh scripts/deps.sh bench
	@sh bench/lammps.sh

flow:
	sh cases/channel/cfd/run.sh

# The channel's flow field as a picture: out/channel/flow.png
plot-flow: build
	@sh scripts/deps.sh plot
	@mkdir -p out/channel
	sh scripts/figures.sh flow cases/channel/channel.ini out/channel/flow.png

# Fuzzing (clang's libFuzzer, ASan, UBSan; clang's -fsanitize=undefined has
# float-cast-overflow, gcc's does not): the library built with coverage
# instrumentation into build-fuzz/, one harness a reader (tests/fuzz/), each
# run FUZZ_SECONDS on its seed corpus tests/fuzz/corpus/NAME (new inputs go
# to build-fuzz/corpus/NAME, crashes to build-fuzz/crash-NAME-*).
FUZZ_SECONDS ?= 60
FUZZ_TARGETS  = case initial grid_text grid_vtk reference camera frame detections
FUZZ_SAN      = -O1 -g -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer
FUZZ_BIN      = $(patsubst %,build-fuzz/fuzz_%,$(FUZZ_TARGETS))

fuzz:
	@sh scripts/deps.sh build
	@sh scripts/deps.sh fuzz
	@$(MAKE) --no-print-directory BUILD=build-fuzz CC=clang CFLAGS="$(FUZZ_SAN) -fsanitize=fuzzer-no-link" \
	    build-fuzz/libellipflow.a
	@$(MAKE) --no-print-directory $(FUZZ_BIN)
	@FUZZ_SECONDS=$(FUZZ_SECONDS) sh scripts/fuzz.sh $(FUZZ_TARGETS)

build-fuzz/fuzz_%: tests/fuzz/fuzz_%.c tests/fuzz/fuzz_common.h build-fuzz/libellipflow.a
	clang $(FUZZ_SAN) $(OPENMP) -fsanitize=fuzzer $(CPPFLAGS) -Itests/fuzz $(WARN) $(GSL_CFLAGS) $(HDF5_CFLAGS) $< build-fuzz/libellipflow.a \
	    $(LIBS) -o $@

clean:
	rm -rf build build-asan build-fuzz build-mpi bin

help:
	@sed -n '2,15p' Makefile

-include $(shell find build build-asan build-fuzz build-mpi -name '*.d' 2>/dev/null)
