#include <CLI/CLI.hpp>

int main(int argc, char** argv) {
  CLI::App app{"lost3dsg: a persistent spatio-semantic scene graph database"};
  app.require_subcommand(1);
  CLI11_PARSE(app, argc, argv);
  return 0;
}
