# The paper's experiment (section VII) as an application of the engine over the simulated head:
# the protocol of one seed, the method's additions and their switches, results.json, and the
# aggregate over seeds with its table and plot.
add_library(saccade_experiment STATIC protocol.cpp method.cpp results.cpp aggregate.cpp report.cpp)
target_link_libraries(saccade_experiment PUBLIC saccade_sim nlohmann_json::nlohmann_json)
saccade_warnings(saccade_experiment)
