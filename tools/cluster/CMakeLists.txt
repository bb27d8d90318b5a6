# Running the stages as Slurm jobs (`vantage reconstruct --slurm`,
# `vantage status`): job scripts, submission with dependencies, following
# and retrying tasks, through Slurm's own commands.
add_library(vantage_cluster
  slurm_client.cc
  slurm_run.cc)
target_include_directories(vantage_cluster PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(vantage_cluster
  PUBLIC vantage_base
  PRIVATE nlohmann_json::nlohmann_json)
