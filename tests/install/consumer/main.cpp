// A client of the installed lost3dsg (tests/install/run.sh, docs/install.md): applies a stream to
// a new database with the libraries, then asks where the hammer is.   consumer DB STREAM
#include <fstream>
#include <iostream>

#include <lost3dsg/engine/store/store.h>
#include <lost3dsg/engine/tracking/scene_update.h>
#include <lost3dsg/ingest/ingest.h>
#include <lost3dsg/query/command.h>

int main(int argc, char** argv) {
  if (argc != 3) return 2;
  {
    lost3dsg::Store store = lost3dsg::Store::open(argv[1], lost3dsg::OpenMode::kCreate);
    lost3dsg::SceneUpdater updater(store, lost3dsg::UpdateConfig::builtin("default"));
    std::ifstream stream(argv[2]);
    auto summary = lost3dsg::ingest_stream(stream, store, updater, {argv[2]}, {});
    std::cout << summary.applied << " lines applied, " << summary.rejected << " rejected\n";
  }  // the writer closes before the query opens the database read-only
  return lost3dsg::query::run_command(argv[1], "where is the hammer", {}, std::cout, std::cerr);
}
