// placeholder replaced below
#include "twin/app/commands.h"
namespace props {
void addIkConvergenceCommand(CLI::App&) {}
}  // namespace props
