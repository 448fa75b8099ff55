# supervisor: watchdogs, the fault -> safe-state policy, BWS_SAFETY messages, shutdown signals.
add_library(bws_supervisor faults.cpp supervisor.cpp safety_message.cpp shutdown.cpp)
target_include_directories(bws_supervisor PUBLIC ${PROJECT_SOURCE_DIR}/engine)
target_link_libraries(bws_supervisor PUBLIC bws_core bws_msgs)
