# sim: the simulated BWS plant (lift, harness, body, load cell, belt) and the
# simulated devices on it (docs/plant.md).
add_library(bws_sim
  plant_parameters.cpp lift_axis.cpp belt_axis.cpp load_cell_sensor.cpp plant.cpp
  sim_lift_drive.cpp sim_treadmill_drive.cpp sim_load_cell.cpp sim_rig.cpp)
target_include_directories(bws_sim PUBLIC ${PROJECT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/engine)
target_link_libraries(bws_sim PUBLIC bws_core bws_msgs)

# Identification experiments on the simulated plant (step, sine sweep), for
# `bws identify --sim`, the identification tests and eval_identification.
add_library(bws_sim_experiments identification_experiment.cpp)
target_include_directories(bws_sim_experiments PUBLIC ${PROJECT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/engine)
target_link_libraries(bws_sim_experiments PUBLIC bws_sim bws_identification)
