// symdock command-line tool: thin layer over the libraries.
#include <CLI/CLI.hpp>

int main(int argc, char** argv) {
  CLI::App app{"symdock: deformation docking of free-floating symmetric adaptive structures"};
  app.require_subcommand(1);
  CLI11_PARSE(app, argc, argv);
  return 0;
}
