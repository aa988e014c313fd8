// The MPI module (analysis/process_group.h): started only under mpirun. The study calls MPI
// from its main thread alone (points run on threads, results travel between calls), so
// MPI_THREAD_FUNNELED is enough.
#include <dlfcn.h>
#include <mpi.h>

#include <climits>
#include <cstdlib>
#include <string>
#include <vector>

namespace {

void finish() {
  int finalized = 0;
  MPI_Finalized(&finalized);
  if (!finalized) MPI_Finalize();
}

std::string mpi_error_text(int code) {
  char text[MPI_MAX_ERROR_STRING];
  int length = 0;
  MPI_Error_string(code, text, &length);
  return std::string(text, static_cast<std::size_t>(length));
}

}  // namespace

extern "C" bool aeroblocks_mpi_start(int* rank, int* size, std::string* error) {
  // This module was opened with RTLD_LOCAL, and so was libmpi with it; Open MPI's own plugins
  // (the launcher's PMIx among them) then cannot see libmpi's symbols and MPI quietly starts
  // as a lone singleton. Make libmpi global first (the workaround mpi4py uses as well).
  Dl_info info;
  if (dladdr(reinterpret_cast<void*>(&MPI_Init_thread), &info) && info.dli_fname)
    dlopen(info.dli_fname, RTLD_NOW | RTLD_GLOBAL | RTLD_NOLOAD);
  int provided = 0;
  int code = MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided);
  if (code != MPI_SUCCESS) {
    *error = mpi_error_text(code);
    return false;
  }
  std::atexit(finish);  // the module is never closed, so this stays valid until exit
  MPI_Comm_set_errhandler(MPI_COMM_WORLD, MPI_ERRORS_RETURN);
  MPI_Comm_rank(MPI_COMM_WORLD, rank);
  MPI_Comm_size(MPI_COMM_WORLD, size);
  return true;
}

extern "C" bool aeroblocks_mpi_gather_to_all(const std::string* mine, std::vector<std::string>* all, std::string* error) {
  int size = 1;
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  if (mine->size() > static_cast<std::size_t>(INT_MAX) / static_cast<std::size_t>(size)) {
    *error = "a process's results exceed what one MPI gather carries (" + std::to_string(mine->size()) + " bytes)";
    return false;
  }
  const int length = static_cast<int>(mine->size());
  std::vector<int> lengths(static_cast<std::size_t>(size)), offsets(static_cast<std::size_t>(size));
  int code = MPI_Allgather(&length, 1, MPI_INT, lengths.data(), 1, MPI_INT, MPI_COMM_WORLD);
  if (code != MPI_SUCCESS) {
    *error = mpi_error_text(code);
    return false;
  }
  long long total = 0;
  for (int r = 0; r < size; ++r) {
    offsets[static_cast<std::size_t>(r)] = static_cast<int>(total);
    total += lengths[static_cast<std::size_t>(r)];
    if (total > INT_MAX) {
      *error = "the gathered results exceed what one MPI gather carries";
      return false;
    }
  }
  std::string buffer(static_cast<std::size_t>(total), '\0');
  code = MPI_Allgatherv(mine->data(), length, MPI_CHAR, buffer.data(), lengths.data(), offsets.data(), MPI_CHAR,
                        MPI_COMM_WORLD);
  if (code != MPI_SUCCESS) {
    *error = mpi_error_text(code);
    return false;
  }
  all->clear();
  for (int r = 0; r < size; ++r)
    all->push_back(buffer.substr(static_cast<std::size_t>(offsets[static_cast<std::size_t>(r)]),
                                 static_cast<std::size_t>(lengths[static_cast<std::size_t>(r)])));
  return true;
}
