# campaign: bench and montecarlo as library functions. The runs of a campaign (threads, MPI ranks
# through an injected Distribution), their CSV rows, the statistics and the summary files.
# nlohmann_json is public (the summaries are JSON values); OMPL only for its version in the bench logs.
symdock_add_library(NAME campaign DEPS symdock::handoff nlohmann_json::nlohmann_json fmt::fmt
                    PRIVATE symdock_ompl yaml-cpp)
