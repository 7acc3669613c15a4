#include "twin/app/commands.h"

int main(int argc, char** argv) {
  return props::runMain(argc, argv);
}
