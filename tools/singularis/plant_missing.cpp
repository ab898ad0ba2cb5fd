#include "args.hpp"
#include "commands.hpp"
namespace singularis::cli {
int runPlantCommand(int, char**) { throw UsageError("the plant verb is not built"); }
}  // namespace singularis::cli
