# Integration tests: real processes on loopback/ipc, driven by Python scripts that read the
# output with h5py as a user would. Debian's python3 (with python3-h5py) is required.
find_program(WURSTER_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH REQUIRED)
execute_process(COMMAND ${WURSTER_PYTHON} -c "import h5py, numpy"
                RESULT_VARIABLE _h5py_missing OUTPUT_QUIET ERROR_QUIET)
if(_h5py_missing)
  message(FATAL_ERROR "${WURSTER_PYTHON} cannot import h5py/numpy: run scripts/install-deps.sh")
endif()
execute_process(COMMAND ${WURSTER_PYTHON} -c "import zmq"
                RESULT_VARIABLE _pyzmq_missing OUTPUT_QUIET ERROR_QUIET)
if(_pyzmq_missing)
  message(FATAL_ERROR "${WURSTER_PYTHON} cannot import zmq (python3-zmq, the rogue-client "
                      "test's): run scripts/install-deps.sh")
endif()

set(_it ${CMAKE_CURRENT_SOURCE_DIR}/integration)
set(_env "WURSTER_BIN=${CMAKE_BINARY_DIR}/bin;WURSTER_SOURCE=${CMAKE_SOURCE_DIR};PYTHONDONTWRITEBYTECODE=1")
set(_exes wurster coupler dem-node cfd-node drying-node)

function(wurster_py_test name)
  cmake_parse_arguments(T "SERIAL" "TIMEOUT" "ARGS" ${ARGN})
  add_test(NAME ${name} COMMAND ${WURSTER_PYTHON} ${T_ARGS})
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 120)
  endif()
  set_tests_properties(${name} PROPERTIES ENVIRONMENT "${_env}" TIMEOUT ${T_TIMEOUT} LABELS integration)
  if(T_SERIAL)
    # Timing assertions (stop within 5 s) must not compete with other tests for the 2 cores.
    set_tests_properties(${name} PROPERTIES RUN_SERIAL TRUE)
  endif()
endfunction()

wurster_py_test(integration.terminal_velocity TIMEOUT 300 ARGS ${_it}/test_terminal_velocity.py)
wurster_py_test(integration.terminal_velocity_fv TIMEOUT 600 ARGS ${_it}/test_terminal_velocity_fv.py)
wurster_py_test(integration.processes_by_hand ARGS ${_it}/test_protocol.py)
wurster_py_test(integration.drying_balance ARGS ${_it}/test_drying_balance.py)
wurster_py_test(integration.drying_gas ARGS ${_it}/test_drying_gas.py)
wurster_py_test(integration.pellet_energy TIMEOUT 600 ARGS ${_it}/test_pellet_energy.py)
wurster_py_test(integration.packed_bed_ergun TIMEOUT 300 ARGS ${_it}/test_packed_bed.py)
wurster_py_test(integration.coarse_coupling TIMEOUT 300 ARGS ${_it}/test_coarse_coupling.py)
wurster_py_test(integration.coupling_schemes TIMEOUT 300 ARGS ${_it}/test_coupling_schemes.py)
wurster_py_test(integration.shared_memory TIMEOUT 300 ARGS ${_it}/test_shared_memory.py)
wurster_py_test(integration.stale_sockets TIMEOUT 120 ARGS ${_it}/test_stale_sockets.py)
# Ten stranger messages (pyzmq) to a live run over the private ipc socket and over tcp with
# the launcher's keys: the run finishes normally, the coupler log counts them (issue 17).
wurster_py_test(integration.rogue_clients.ipc TIMEOUT 120 ARGS ${_it}/test_rogue_clients.py ipc)
wurster_py_test(integration.rogue_clients.tcp TIMEOUT 120 ARGS ${_it}/test_rogue_clients.py tcp)
wurster_py_test(integration.model_swap TIMEOUT 300 ARGS ${_it}/test_model_swap.py)
wurster_py_test(integration.umf_ramp TIMEOUT 900 ARGS ${_it}/test_umf_ramp.py)
# The same coupled verification through the LIGGGHTS DEM backend (docs/dem-backends.md):
# terminal velocity and packed bed vs Ergun within their own tolerances; skipped (77) when
# the build has no LIGGGHTS (dem-node/CMakeLists.txt: libliggghts-dev not found).
# The fluidized bed and U_mf with the CI's own end time, tolerance and ramp (the scripts'
# defaults), the backend as the last argument.
foreach(_t terminal_velocity:test_terminal_velocity.py packed_bed_ergun:test_packed_bed.py
        fluidized_bed_weight:test_fluidized_bed.py:0.3:0.15 umf_ramp:test_umf_ramp.py:0.3:0.2:0.5)
  string(REPLACE ":" ";" _t ${_t})
  list(POP_FRONT _t _name _script)
  wurster_py_test(integration.${_name}.liggghts TIMEOUT 900 ARGS ${_it}/${_script} ${_t} liggghts)
  set_tests_properties(integration.${_name}.liggghts PROPERTIES SKIP_RETURN_CODE 77
    ENVIRONMENT "${_env};WURSTER_HAVE_LIGGGHTS=${WURSTER_HAVE_LIGGGHTS}")
endforeach()
wurster_py_test(integration.fluidized_bed_weight TIMEOUT 900 ARGS ${_it}/test_fluidized_bed.py)
foreach(proc coupler dem-node cfd-node drying-node)
  wurster_py_test(integration.sigkill.${proc} SERIAL ARGS ${_it}/test_faults.py kill ${proc})
endforeach()
foreach(proc dem-node cfd-node drying-node)
  wurster_py_test(integration.sigstop.${proc} SERIAL ARGS ${_it}/test_faults.py hang ${proc})
endforeach()
wurster_py_test(integration.ctrl_c SERIAL ARGS ${_it}/test_faults.py interrupt)
# Kill-and-restart: SIGKILL at seeded random moments, --restart until done, outputs bitwise
# equal to an uninterrupted run (settling bed + fv + drying; a mixture poured into the
# STREA-1 vessel; and the prescribed-gas tube with spray, the first quickstart).
wurster_py_test(integration.restart.bed TIMEOUT 300 ARGS ${_it}/test_restart.py bed 1 4)
wurster_py_test(integration.restart.tube_spray TIMEOUT 300 ARGS ${_it}/test_restart.py tube-spray 3 3)
wurster_py_test(integration.restart.vessel TIMEOUT 300 ARGS ${_it}/test_restart.py vessel 1 4)
wurster_py_test(integration.sweep TIMEOUT 300 ARGS ${_it}/test_sweep.py)
wurster_py_test(integration.sweep_short TIMEOUT 300 ARGS ${_it}/test_sweep_short.py)
wurster_py_test(integration.cli ARGS ${_it}/test_cli.py)
# wurster study on the tests' tiny study: runs, table, skip, refusal, interrupt and resume.
wurster_py_test(integration.study TIMEOUT 300 ARGS ${_it}/test_study.py)
# --records: finished runs kept for a fresh clone elsewhere, reused, replaced when changed.
wurster_py_test(integration.study_records TIMEOUT 300 ARGS ${_it}/test_study_records.py)
# The shipped studies' run.output settings give the frames the analysis needs (0.2 s of the
# packed bed with base-case's and drag-laws's output keys).
wurster_py_test(integration.study_output TIMEOUT 300 ARGS ${_it}/test_study_output.py)
# `wurster geometry export`: the STREA-1 vessel as STL, read back (issue 14).
wurster_py_test(integration.geometry_export TIMEOUT 60 ARGS ${_it}/test_geometry_export.py)
wurster_py_test(integration.apt_mirror TIMEOUT 30 ARGS ${_it}/test_apt_mirror.py)
wurster_py_test(integration.run_dir TIMEOUT 180 ARGS ${_it}/test_run_dir.py)
wurster_py_test(integration.sigpipe TIMEOUT 60 ARGS ${_it}/test_sigpipe.py)
# A real full disk: a small tmpfs, mounted when the tests run as root; skipped (77) otherwise.
wurster_py_test(integration.disk_full TIMEOUT 120 ARGS ${_it}/test_disk_full.py)
set_tests_properties(integration.disk_full PROPERTIES SKIP_RETURN_CODE 77)

# The standalone DEM on 1, 2 and 4 MPI ranks bitwise equal to one process
# (docs/parallel-dem.md); skipped (77) without mpirun.
wurster_py_test(integration.dem_ranks TIMEOUT 600 ARGS ${_it}/test_dem_ranks.py)
set_tests_properties(integration.dem_ranks PROPERTIES SKIP_RETURN_CODE 77)
# The coupled DEM over 2 ranks (`wurster run` with dem.ranks 2: each rank exchanges its own
# particles with the coupler) bitwise equal to one dem-node process (docs/parallel-dem.md).
wurster_py_test(integration.coupled_ranks TIMEOUT 600 ARGS ${_it}/test_coupled_ranks.py 2)
set_tests_properties(integration.coupled_ranks PROPERTIES SKIP_RETURN_CODE 77)
# Coupled verification with the DEM on 2 ranks (WURSTER_DEM_RANKS, harness.py), the same
# scripts and tolerances as the single-rank tests; skipped (77) without mpirun. The
# fluidized bed and U_mf take 30,000 and 100,000 DEM steps, each ending in an exchange of
# the ranks: they fit because a waiting rank sleeps instead of yielding (docs/parallel-dem.md,
# "Waiting ranks") and a neighbour build is one exchange; terminal velocity (900,000 steps,
# one pellet) because ranks with one point to share go solo (no exchange a step).
# Measured 2026-12-25 alone on the 2-core machine at load 9-12 (nice 5): terminal velocity
# 68 s, fluidized bed 132 s, U_mf 450 s; through LIGGGHTS (above) fluidized bed 206 s, U_mf
# 392 s. At that load one process was the slowest: U_mf to 0.05 s took 18-32 s on one
# process, 8-19 s on 2 ranks, 5-13 s through LIGGGHTS (interleaved runs).
foreach(_t terminal_velocity:test_terminal_velocity.py packed_bed_ergun:test_packed_bed.py
        fluidized_bed_weight:test_fluidized_bed.py umf_ramp:test_umf_ramp.py)
  string(REPLACE ":" ";" _t ${_t})
  list(POP_FRONT _t _name _script)
  wurster_py_test(integration.${_name}.ranks2 TIMEOUT 900 ARGS ${_it}/${_script})
  set_tests_properties(integration.${_name}.ranks2 PROPERTIES SKIP_RETURN_CODE 77
    ENVIRONMENT "${_env};WURSTER_DEM_RANKS=2")
endforeach()

# The coupled gas over 2 ranks (`wurster run` with cfd.ranks 2: each rank exchanges the
# cells of its z-planes with the coupler), with and without dem.ranks 2, and restarted on 2
# and 1 ranks, against one process (docs/parallel-cfd.md); the packed bed against Ergun with
# the gas on 2 ranks, and with the DEM and the gas on 2 ranks each (WURSTER_CFD_RANKS,
# harness.py), within the test's own 2 %; and the fluidized bed's pressure drop against the
# bed weight with the gas on 2 ranks, within its own 15 % (68 s alone on the quiet 2-core
# machine, 1.55 % error; 3 min 41 s at load 5: hypre's small collectives each wait for a
# time slice on oversubscribed cores). U_mf's ramp with the gas on ranks is not in the
# suite (bench/run-coupled-verification.sh); terminal velocity uses the prescribed gas.
wurster_py_test(integration.coupled_cfd_ranks TIMEOUT 600 ARGS ${_it}/test_coupled_cfd_ranks.py)
set_tests_properties(integration.coupled_cfd_ranks PROPERTIES SKIP_RETURN_CODE 77)
wurster_py_test(integration.packed_bed_ergun.cfdranks2 TIMEOUT 300 ARGS ${_it}/test_packed_bed.py)
set_tests_properties(integration.packed_bed_ergun.cfdranks2 PROPERTIES SKIP_RETURN_CODE 77
  ENVIRONMENT "${_env};WURSTER_CFD_RANKS=2")
wurster_py_test(integration.packed_bed_ergun.cfdranks2_demranks2 TIMEOUT 300
  ARGS ${_it}/test_packed_bed.py)
set_tests_properties(integration.packed_bed_ergun.cfdranks2_demranks2 PROPERTIES
  SKIP_RETURN_CODE 77 ENVIRONMENT "${_env};WURSTER_CFD_RANKS=2;WURSTER_DEM_RANKS=2")
wurster_py_test(integration.fluidized_bed_weight.cfdranks2 TIMEOUT 900
  ARGS ${_it}/test_fluidized_bed.py)
set_tests_properties(integration.fluidized_bed_weight.cfdranks2 PROPERTIES
  SKIP_RETURN_CODE 77 ENVIRONMENT "${_env};WURSTER_CFD_RANKS=2")

# A standalone DEM restarted on another rank count (2->1, 1->2, 2->4, 4->2) continues
# bitwise as the uninterrupted run (docs/parallel-dem.md); skipped (77) without mpirun.
wurster_py_test(integration.dem_restart_ranks TIMEOUT 600 ARGS ${_it}/test_dem_restart_ranks.py)
set_tests_properties(integration.dem_restart_ranks PROPERTIES SKIP_RETURN_CODE 77)
# A coupled run (wurster run --restart) continued on another dem.ranks, 1 -> 2 and 2 -> 1,
# bitwise the uninterrupted run (docs/parallel-dem.md); skipped (77) without mpirun.
wurster_py_test(integration.coupled_restart_ranks TIMEOUT 300 ARGS ${_it}/test_coupled_restart_ranks.py)
set_tests_properties(integration.coupled_restart_ranks PROPERTIES SKIP_RETURN_CODE 77)

# The gas solver with hypre's pressure solve on 1, 2 and 4 MPI ranks against one process,
# the quickstart's coater among the cases
# (docs/parallel-cfd.md); skipped (77) without mpirun.
wurster_py_test(integration.cfd_ranks TIMEOUT 600 ARGS ${_it}/test_cfd_ranks.py)
set_tests_properties(integration.cfd_ranks PROPERTIES SKIP_RETURN_CODE 77)

# The computed distributor split through the real processes (docs/models/distributor.md).
wurster_py_test(integration.distributor_split TIMEOUT 300 ARGS ${_it}/test_distributor_split.py)

# One test per invalid config, matching its `# expect:` lines.
file(GLOB _invalid CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/invalid-configs/*.yaml)
foreach(f ${_invalid})
  get_filename_component(stem ${f} NAME_WE)
  wurster_py_test(invalid_config.${stem} ARGS ${_it}/check_invalid_config.py ${f})
endforeach()

# One test per refused `wurster slurm` (config and options), matching its `# expect:` lines.
file(GLOB _invalid_slurm CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/invalid-slurm/*.yaml)
foreach(f ${_invalid_slurm})
  get_filename_component(stem ${f} NAME_WE)
  wurster_py_test(invalid_slurm.${stem} ARGS ${_it}/check_invalid_slurm.py ${f})
endforeach()
# The batch script of `wurster slurm`: its content, and two jobs (the second a restart on
# another dem.ranks) run here through a stand-in srun (fake-slurm/srun), bitwise an
# uninterrupted run.
wurster_py_test(integration.slurm TIMEOUT 300 ARGS ${_it}/test_slurm.py)
# One test per invalid study file (wurster study), matching its `# expect:` lines.
file(GLOB _invalid_studies CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/invalid-studies/*.yaml)
foreach(f ${_invalid_studies})
  get_filename_component(stem ${f} NAME_WE)
  wurster_py_test(invalid_study.${stem} ARGS ${_it}/check_invalid_study.py ${f})
endforeach()

# A poured monodisperse bed settles to a solids fraction of 0.58-0.64 (issue 3, dem-node
# standalone, 3,500 spheres).
wurster_py_test(integration.poured_packing TIMEOUT 600 ARGS ${_it}/test_poured_packing.py)

# The quickstart (configs/default.yaml) starts, writes a complete run directory, and the
# analysis reads its vessel (cut to 0.05 s; the full run is the README's).
wurster_py_test(integration.quickstart TIMEOUT 600 ARGS ${_it}/test_quickstart.py)
wurster_py_test(python.package TIMEOUT 600 ARGS ${CMAKE_SOURCE_DIR}/python/tests/test_package.py)
wurster_py_test(integration.install TIMEOUT 300 ARGS ${_it}/test_install.py)
# ParaView (pvpython: its own Xdmf3 choice and the legacy reader) and meshio open a short
# quickstart's particles.xmf and gas.xmf and see the run files' frames, counts and arrays.
wurster_py_test(integration.readers TIMEOUT 300 ARGS ${_it}/test_readers.py)

# Every file a comment, config or doc cites is in the repository, and no doc or comment
# names a path that exists only on a developer's machine (issue 18).
add_test(NAME docs.citations COMMAND ${WURSTER_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_citations.py
                                     ${CMAKE_SOURCE_DIR})
set_tests_properties(docs.citations PROPERTIES TIMEOUT 60 LABELS docs)

# Every shipped config must validate.
file(GLOB _presets CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/configs/*.yaml)
foreach(f ${_presets})
  get_filename_component(stem ${f} NAME_WE)
  add_test(NAME config.${stem}.validates COMMAND wurster check ${f})
endforeach()
# Presets in folders (configs/strea1, configs/labcc): config.<folder>.<stem>.validates.
file(GLOB _nested CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/configs/*/*.yaml)
foreach(f ${_nested})
  file(RELATIVE_PATH rel ${CMAKE_SOURCE_DIR}/configs ${f})
  if(rel MATCHES "^studies/")
    continue()  # study files, not run configs: study.<stem>.validates below
  endif()
  string(REGEX REPLACE "\\.yaml$" "" rel ${rel})
  string(REPLACE "/" "." name ${rel})
  add_test(NAME config.${name}.validates COMMAND wurster check ${f})
endforeach()
# Every shipped study file parses and every run (and bed step) of it passes the checks of
# wurster check (wurster study --check), and so does the tests' tiny study.
file(GLOB _studies CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/configs/studies/*.yaml
     ${CMAKE_CURRENT_SOURCE_DIR}/studies/*.yaml)
foreach(f ${_studies})
  get_filename_component(stem ${f} NAME_WE)
  add_test(NAME study.${stem}.validates COMMAND wurster study ${f} --check)
endforeach()
# Each STREA-1 run and LAB CC coating preset runs a few coupling steps with its own
# particles and geometry (test_presets.py). Runs 10, 12 and 14 are the simulations of runs
# 9, 11 and 13 (they differ only in the tracer), so they are validated, not run again.
# Of the LAB CC drying presets, runs 1 (2.6 mm) and 8 (1.8 mm, pure water) run; the others
# differ from them only in air flow, air temperature or spray rate, so they are validated.
file(GLOB _runs CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/configs/strea1/run-*.yaml
     ${CMAKE_SOURCE_DIR}/configs/labcc/coating-*.yaml
     ${CMAKE_SOURCE_DIR}/configs/labcc/drying-[18].yaml)
foreach(f ${_runs})
  file(RELATIVE_PATH rel ${CMAKE_SOURCE_DIR}/configs ${f})
  if(rel MATCHES "run-1[024]\\.yaml$")
    continue()
  endif()
  string(REGEX REPLACE "\\.yaml$" "" name ${rel})
  string(REPLACE "/" "." name ${name})
  wurster_py_test(integration.preset.${name} TIMEOUT 900 ARGS ${_it}/test_presets.py ${rel})
endforeach()

# The README's quoted figures (its quickstart table) are what the README's first command
# gives with the current code: scripts/readme-figures.py runs the 3 s quickstart and
# compares (fix with scripts/readme-figures.py --write).
wurster_py_test(docs.readme_figures TIMEOUT 1200 ARGS ${CMAKE_SOURCE_DIR}/scripts/readme-figures.py --check)

# Style: every C++ file formatted as .clang-format says (issue 19; scripts/check-format.sh --fix).
add_test(NAME style.clang_format COMMAND bash ${CMAKE_SOURCE_DIR}/scripts/check-format.sh)
set_tests_properties(style.clang_format PROPERTIES TIMEOUT 120 LABELS style)

# Sizes (issue 19): no file over 800 lines and no function over 120 lines in coupler/,
# cfd-node/, dem-node/, drying-node/ except those listed with a reason in
# scripts/size-exceptions.txt; the self-test shows the check catches each kind of breach.
add_test(NAME style.sizes COMMAND ${WURSTER_PYTHON} ${CMAKE_SOURCE_DIR}/scripts/check-sizes.py)
add_test(NAME style.sizes_selftest COMMAND ${WURSTER_PYTHON} ${CMAKE_SOURCE_DIR}/scripts/check-sizes.py --self-test)
set_tests_properties(style.sizes style.sizes_selftest PROPERTIES TIMEOUT 60 LABELS style)

# Layering (issue 19): no target in libs/ links a target of coupler/, cfd-node/, dem-node/ or
# drying-node/; read from the link graph the top-level CMakeLists.txt writes at configure
# time. The self-test shows the check catches such a link.
add_test(NAME libs.link_no_node_target
         COMMAND ${WURSTER_PYTHON} ${CMAKE_SOURCE_DIR}/scripts/check-layering.py ${CMAKE_BINARY_DIR})
add_test(NAME libs.link_no_node_target_selftest
         COMMAND ${WURSTER_PYTHON} ${CMAKE_SOURCE_DIR}/scripts/check-layering.py --self-test)
set_tests_properties(libs.link_no_node_target libs.link_no_node_target_selftest
                     PROPERTIES TIMEOUT 60 LABELS style)
