# The pure core, one target per concern. Each links only what it uses, so the layering is
# enforced by the linker and by the include graph:
#
#   base (time, configuration errors)      standard library only
#   math (polynomials, quasi-polynomials,  Eigen
#         state-space models, growth fits)
#   model (robot, plant, reference model)  math
#   design (gains, tau_max)                math
#   control (on-board layers, outer layer) model, design
#   safety (watchdog, safe mode, screens)  control, design
#   link (netem impairment and playout,    base
#         lockstep promises, loop timing)
#   scenario (the run's parameters and     model, design, control, safety, link
#             their rules)
#   record (run.csv rows, CSV writer)      scenario
#   nodes (robot, operator and netem       scenario, record
#          cores; the stations; the
#          in-process simulator)
#   config (YAML in and out: yaml_fields,  scenario, yaml-cpp (privately: nobody else sees it)
#           scenario_schema, scenario_yaml)
#
# No middleware and no clock anywhere. tests/core_layering_check.cmake checks the include
# lines against this table (a folder includes only the folders below it; record and nodes
# not the YAML side of config/), no middleware anywhere, yaml-cpp only inside config/, and
# only the standard library and Eigen in base, math, model, design and control.
function(ddmr_core_library name)
  add_library(${name} STATIC ${ARGN})
  target_include_directories(${name} PUBLIC ${PROJECT_SOURCE_DIR}/common)
endfunction()

ddmr_core_library(ddmr_base base/time.cpp base/config_error.cpp)

ddmr_core_library(ddmr_math math/quasi_polynomial.cpp math/growth_fit.cpp math/linear_model.cpp)
target_link_libraries(ddmr_math PUBLIC ddmr_base Eigen3::Eigen)

ddmr_core_library(ddmr_model model/robot_params.cpp model/plant.cpp model/reference_model.cpp)
target_link_libraries(ddmr_model PUBLIC ddmr_math)

ddmr_core_library(ddmr_design design/design.cpp)
target_link_libraries(ddmr_design PUBLIC ddmr_math)

# The search for a design meeting a delay bound (ddmr-design).
ddmr_core_library(ddmr_synthesis design/synthesis.cpp)
target_link_libraries(ddmr_synthesis PUBLIC ddmr_design)

ddmr_core_library(ddmr_control control/onboard_controller.cpp control/outer_layer.cpp control/signals.cpp
                  control/linearised_loop.cpp control/loopback_rebuild.cpp control/command_rebuild.cpp
                  control/heading_channel.cpp control/uplink_rebuild.cpp)
target_link_libraries(ddmr_control PUBLIC ddmr_model ddmr_design)

ddmr_core_library(ddmr_safety safety/watchdog.cpp safety/safe_mode.cpp safety/sample_screen.cpp)
target_link_libraries(ddmr_safety PUBLIC ddmr_design ddmr_control)

ddmr_core_library(ddmr_link link/netem.cpp link/loop_timing.cpp)
target_link_libraries(ddmr_link PUBLIC ddmr_base)

ddmr_core_library(ddmr_scenario config/scenario.cpp config/resting.cpp config/run_timing.cpp)
target_link_libraries(ddmr_scenario PUBLIC ddmr_model ddmr_design ddmr_control ddmr_safety ddmr_link)

ddmr_core_library(ddmr_record record/run_recorder.cpp record/csv_writer.cpp)
target_link_libraries(ddmr_record PUBLIC ddmr_scenario)

ddmr_core_library(ddmr_nodes nodes/stations.cpp nodes/netem_links.cpp nodes/agreement.cpp nodes/robot_node.cpp
  nodes/operator_node.cpp nodes/netem_node.cpp nodes/simulation.cpp)
target_link_libraries(ddmr_nodes PUBLIC ddmr_scenario ddmr_record)

ddmr_core_library(ddmr_config config/yaml_fields.cpp config/scenario_schema.cpp config/scenario_yaml.cpp)
target_link_libraries(ddmr_config PUBLIC ddmr_scenario PRIVATE yaml-cpp)

# Everything above, for the processes and tools that use the whole core.
add_library(ddmr_core INTERFACE)
target_link_libraries(ddmr_core INTERFACE ddmr_nodes ddmr_config)
