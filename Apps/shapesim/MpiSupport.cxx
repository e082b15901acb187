#include "MpiSupport.h"

#include "ShapeSimApp.h"

#include "vtkImageData.h"
#include "vtkNew.h"
#include "vtkSMPTools.h"
#include "vtkXMLImageDataReader.h"
#include "vtkXMLImageDataWriter.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <limits>
#include <new>
#include <streambuf>
#include <thread>

#ifdef SHAPESIM_HAVE_MPI
// The C API only: Open MPI's mpi.h would pull in its deprecated C++ bindings.
#define OMPI_SKIP_MPICXX 1
#define MPICH_SKIP_MPICXX 1
#include <mpi.h>
#include <sched.h>
#endif

namespace shapesim
{
namespace mpi
{
namespace
{
// Holds back a non-root rank's stderr; keeps the last part of it only.
class HeldBackBuffer : public std::streambuf
{
public:
  std::string Text;

protected:
  int_type overflow(int_type c) override
  {
    if (c != traits_type::eof())
    {
      this->Append(std::string(1, traits_type::to_char_type(c)));
    }
    return traits_type::not_eof(c);
  }
  std::streamsize xsputn(const char* s, std::streamsize n) override
  {
    this->Append(std::string(s, static_cast<size_t>(n)));
    return n;
  }

private:
  void Append(const std::string& s)
  {
    constexpr size_t limit = 1 << 16;
    this->Text += s;
    if (this->Text.size() > 2 * limit)
    {
      this->Text.erase(0, this->Text.size() - limit);
    }
  }
};

class NullBuffer : public std::streambuf
{
protected:
  int_type overflow(int_type c) override { return traits_type::not_eof(c); }
  std::streamsize xsputn(const char*, std::streamsize n) override { return n; }
};

struct State
{
  bool Active = false;
  int Rank = 0;
  int Size = 1;
  // Set when the exception now unwinding was agreed by every rank.
  bool FailureAgreed = false;
  HeldBackBuffer HeldBack;
  NullBuffer Null;
  std::streambuf* OriginalOut = nullptr;
  std::streambuf* OriginalErr = nullptr;
#ifdef SHAPESIM_HAVE_MPI
  // The exit handshake has a communicator of its own, so it can never be
  // matched against a collective another rank is still waiting in.
  MPI_Comm ExitComm = MPI_COMM_NULL;
#endif
};

State& Global()
{
  static State state;
  return state;
}

// How many processes the launcher says it started: 0 when no launcher,
// -1 when one did but did not say how many.
int LauncherSize()
{
  for (const char* name : { "OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_SIZE" })
  {
    if (const char* value = std::getenv(name))
    {
      return std::max(1, std::atoi(value));
    }
  }
  for (const char* name : { "PMIX_RANK", "PMI_RANK", "OMPI_COMM_WORLD_RANK" })
  {
    if (std::getenv(name))
    {
      return -1;
    }
  }
  return 0;
}

enum FailureKind : long long
{
  NoFailure = 0,
  Input = 1,
  Usage = 2,
  Internal = 3,
  OutOfMemory = 4
};

#ifdef SHAPESIM_HAVE_MPI
constexpr int ChunkBytes = 1 << 30; // MPI counts are int

void BroadcastBytes(std::string& bytes, int root)
{
  unsigned long long size = bytes.size();
  MPI_Bcast(&size, 1, MPI_UNSIGNED_LONG_LONG, root, MPI_COMM_WORLD);
  bytes.resize(static_cast<size_t>(size));
  for (unsigned long long done = 0; done < size;)
  {
    const int count = static_cast<int>(std::min<unsigned long long>(ChunkBytes, size - done));
    MPI_Bcast(&bytes[static_cast<size_t>(done)], count, MPI_BYTE, root, MPI_COMM_WORLD);
    done += static_cast<unsigned long long>(count);
  }
}

// Threads per rank for vtkSMPTools: the cores this process is bound to, or,
// unbound, this node's cores shared among its ranks (so `mpirun -np 2` on
// two cores runs two threads, not four). VTK_SMP_MAX_THREADS overrides.
void ChooseThreads()
{
  if (std::getenv("VTK_SMP_MAX_THREADS"))
  {
    return;
  }
  MPI_Comm node;
  MPI_Comm_split_type(MPI_COMM_WORLD, MPI_COMM_TYPE_SHARED, 0, MPI_INFO_NULL, &node);
  int local = 1;
  MPI_Comm_size(node, &local);
  MPI_Comm_free(&node);
  const int hardware = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  cpu_set_t set;
  int bound = hardware;
  if (sched_getaffinity(0, sizeof(set), &set) == 0)
  {
    bound = std::max(1, CPU_COUNT(&set));
  }
  const int threads = bound < hardware ? bound : std::max(1, hardware / std::max(1, local));
  vtkSMPTools::Initialize(threads);
}
#endif
}

bool Compiled()
{
#ifdef SHAPESIM_HAVE_MPI
  return true;
#else
  return false;
#endif
}

bool Initialize(int* argc, char*** argv)
{
  const int launched = LauncherSize();
  if (launched == 0)
  {
    return true;
  }
#ifdef SHAPESIM_HAVE_MPI
  State& state = Global();
  int provided = 0;
  // Only the main thread calls MPI; vtkSMPTools' threads never do.
  MPI_Init_thread(argc, argv, MPI_THREAD_FUNNELED, &provided);
  state.Active = true;
  MPI_Comm_rank(MPI_COMM_WORLD, &state.Rank);
  MPI_Comm_size(MPI_COMM_WORLD, &state.Size);
  MPI_Comm_dup(MPI_COMM_WORLD, &state.ExitComm);
  ChooseThreads();
  if (state.Rank != 0)
  {
    state.OriginalOut = std::cout.rdbuf(&state.Null);
    state.OriginalErr = std::cerr.rdbuf(&state.HeldBack);
  }
  return true;
#else
  (void)argc;
  (void)argv;
  if (launched > 1)
  {
    std::cerr << "shapesim: error: started by an MPI launcher as " << launched
              << " processes, but this shapesim was built without MPI: each would run the "
                 "whole command; run it without mpirun, or rebuild with libopenmpi-dev"
              << std::endl;
    return false;
  }
  return true;
#endif
}

int Finalize(int exitCode)
{
  State& state = Global();
  if (!state.Active)
  {
    return exitCode;
  }
#ifdef SHAPESIM_HAVE_MPI
  std::cout.flush();
  std::cerr.flush();
  std::string heldBack;
  if (state.OriginalErr)
  {
    std::cout.rdbuf(state.OriginalOut);
    std::cerr.rdbuf(state.OriginalErr);
    heldBack.swap(state.HeldBack.Text);
  }
  auto release = [&]()
  {
    if (!heldBack.empty())
    {
      std::cerr << "[rank " << state.Rank << "] " << heldBack << std::flush;
    }
  };

  // Everybody's exit code. A rank that succeeded finished every collective,
  // so it waits as long as it takes; a rank that failed on its own may have
  // left the others inside a collective, so it waits a while, then aborts.
  std::vector<int> codes(static_cast<size_t>(state.Size), 0);
  MPI_Request request;
  MPI_Iallgather(&exitCode, 1, MPI_INT, codes.data(), 1, MPI_INT, state.ExitComm, &request);
  const auto start = std::chrono::steady_clock::now();
  double patience = 30.0;
  if (const char* value = std::getenv("SHAPESIM_MPI_EXIT_TIMEOUT"))
  {
    patience = std::max(0.0, std::atof(value));
  }
  for (int done = 0;;)
  {
    MPI_Test(&request, &done, MPI_STATUS_IGNORE);
    if (done)
    {
      break;
    }
    if (exitCode != 0 &&
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() > patience)
    {
      release();
      std::cerr << "shapesim: rank " << state.Rank << " failed (exit " << exitCode
                << ") while other ranks still work; aborting the job" << std::endl;
      MPI_Abort(MPI_COMM_WORLD, exitCode);
      return exitCode;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  // Rank 0 already said what went wrong unless this rank failed alone.
  if (state.Rank != 0 && exitCode != 0 && !state.FailureAgreed && codes[0] != exitCode)
  {
    release();
  }
  MPI_Comm_free(&state.ExitComm);
  MPI_Finalize();
  state.Active = false;
  return *std::max_element(codes.begin(), codes.end());
#else
  return exitCode;
#endif
}

bool Active()
{
  return Global().Active;
}

int Rank()
{
  return Global().Rank;
}

int Size()
{
  return Global().Size;
}

void Barrier()
{
#ifdef SHAPESIM_HAVE_MPI
  if (Active())
  {
    MPI_Barrier(MPI_COMM_WORLD);
  }
#endif
}

std::vector<std::string> AllGather(const std::string& mine)
{
  std::vector<std::string> all(static_cast<size_t>(Size()));
  if (!Active())
  {
    all[0] = mine;
    return all;
  }
#ifdef SHAPESIM_HAVE_MPI
  // One broadcast per rank: sizes are not bounded by int, unlike Allgatherv.
  for (int root = 0; root < Size(); ++root)
  {
    if (root == Rank())
    {
      all[static_cast<size_t>(root)] = mine;
    }
    BroadcastBytes(all[static_cast<size_t>(root)], root);
  }
#endif
  return all;
}

std::vector<std::string> Gather(const std::string& mine)
{
  if (!Active())
  {
    return { mine };
  }
  std::vector<std::string> all;
#ifdef SHAPESIM_HAVE_MPI
  constexpr int sizeTag = 7301, dataTag = 7302;
  if (Rank() == 0)
  {
    all.resize(static_cast<size_t>(Size()));
    all[0] = mine;
    for (int source = 1; source < Size(); ++source)
    {
      unsigned long long size = 0;
      MPI_Recv(
        &size, 1, MPI_UNSIGNED_LONG_LONG, source, sizeTag, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
      std::string& bytes = all[static_cast<size_t>(source)];
      bytes.resize(static_cast<size_t>(size));
      for (unsigned long long done = 0; done < size;)
      {
        const int count = static_cast<int>(std::min<unsigned long long>(ChunkBytes, size - done));
        MPI_Recv(&bytes[static_cast<size_t>(done)],
          count,
          MPI_BYTE,
          source,
          dataTag,
          MPI_COMM_WORLD,
          MPI_STATUS_IGNORE);
        done += static_cast<unsigned long long>(count);
      }
    }
  }
  else
  {
    unsigned long long size = mine.size();
    MPI_Send(&size, 1, MPI_UNSIGNED_LONG_LONG, 0, sizeTag, MPI_COMM_WORLD);
    for (unsigned long long done = 0; done < size;)
    {
      const int count = static_cast<int>(std::min<unsigned long long>(ChunkBytes, size - done));
      MPI_Send(mine.data() + done, count, MPI_BYTE, 0, dataTag, MPI_COMM_WORLD);
      done += static_cast<unsigned long long>(count);
    }
  }
#endif
  return all;
}

std::string Broadcast(const std::string& fromRoot)
{
  std::string bytes = fromRoot;
#ifdef SHAPESIM_HAVE_MPI
  if (Active())
  {
    BroadcastBytes(bytes, 0);
  }
#endif
  return bytes;
}

void Collectively(const std::function<void()>& step, const long long* order)
{
  if (!Active())
  {
    step();
    return;
  }
  long long kind = NoFailure;
  std::string message;
  try
  {
    step();
  }
  catch (const InputError& e)
  {
    kind = Input;
    message = e.what();
  }
  catch (const UsageError& e)
  {
    kind = Usage;
    message = e.what();
  }
  catch (const std::bad_alloc&)
  {
    kind = OutOfMemory;
    message = "out of memory";
  }
  catch (const std::exception& e)
  {
    kind = Internal;
    message = e.what();
  }
  catch (...)
  {
    kind = Internal;
    message = "unknown failure";
  }
#ifdef SHAPESIM_HAVE_MPI
  const long long mine[2] = { kind, kind != NoFailure && order ? *order : 0 };
  std::vector<long long> all(2 * static_cast<size_t>(Size()));
  MPI_Allgather(mine, 2, MPI_LONG_LONG, all.data(), 2, MPI_LONG_LONG, MPI_COMM_WORLD);
  int first = -1;
  for (int r = 0; r < Size(); ++r)
  {
    if (all[2 * r] != NoFailure && (first < 0 || all[2 * r + 1] < all[2 * first + 1]))
    {
      first = r;
    }
  }
  if (first < 0)
  {
    return;
  }
  BroadcastBytes(message, first);
  Global().FailureAgreed = true;
  switch (all[2 * first])
  {
    case Input:
      throw InputError(std::string(), message);
    case Usage:
      throw UsageError(message);
    case OutOfMemory:
      throw std::bad_alloc();
    default:
      throw InternalError(message);
  }
#else
  (void)order;
  (void)kind;
#endif
}

std::vector<size_t> MyShare(size_t n)
{
  std::vector<size_t> share;
  for (size_t i = static_cast<size_t>(Rank()); i < n; i += static_cast<size_t>(Size()))
  {
    share.push_back(i);
  }
  return share;
}

std::vector<int> DealByCost(const std::vector<double>& costs)
{
  std::vector<size_t> order(costs.size());
  for (size_t i = 0; i < order.size(); ++i)
  {
    order[i] = i;
  }
  std::stable_sort(
    order.begin(), order.end(), [&](size_t a, size_t b) { return costs[a] > costs[b]; });
  std::vector<double> load(static_cast<size_t>(Size()), 0.0);
  std::vector<int> owner(costs.size(), 0);
  for (size_t i : order)
  {
    const size_t least =
      static_cast<size_t>(std::min_element(load.begin(), load.end()) - load.begin());
    owner[i] = static_cast<int>(least);
    load[least] += costs[i];
  }
  return owner;
}

std::string SerializeImage(vtkImageData* image)
{
  vtkNew<vtkXMLImageDataWriter> writer;
  writer->SetInputData(image);
  writer->SetWriteToOutputString(true);
  writer->SetDataModeToBinary();
  writer->SetCompressorTypeToLZ4();
  writer->SetHeaderTypeToUInt64();
  if (!writer->Write())
  {
    throw InternalError("cannot serialise a descriptor for the other ranks");
  }
  return writer->GetOutputString();
}

vtkSmartPointer<vtkImageData> DeserializeImage(const std::string& bytes)
{
  vtkNew<vtkXMLImageDataReader> reader;
  reader->SetReadFromInputString(true);
  reader->SetInputString(bytes);
  reader->Update();
  vtkImageData* output = reader->GetOutput();
  if (reader->GetErrorCode() != 0 || !output || output->GetNumberOfPoints() == 0)
  {
    return nullptr;
  }
  vtkSmartPointer<vtkImageData> image = output;
  return image;
}
}
}
