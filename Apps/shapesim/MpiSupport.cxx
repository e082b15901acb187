#include "MpiSupport.h"

#include "ShapeSimApp.h"

#include "vtkCommunicator.h"
#include "vtkMultiProcessController.h"
#include "vtkMultiProcessStream.h"
#include "vtkSMPTools.h"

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

#include "vtkMPIController.h"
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
  vtkSmartPointer<vtkMPIController> Controller;
#endif
};

State& Global()
{
  static State state;
  return state;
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
  state.Controller = vtkSmartPointer<vtkMPIController>::New();
  state.Controller->Initialize(argc, argv, 1);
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
  state.Controller->Finalize(1);
  state.Controller = nullptr;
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
  if (vtkMultiProcessController* controller = Controller())
  {
    controller->Barrier();
  }
}

vtkMultiProcessController* Controller()
{
#ifdef SHAPESIM_HAVE_MPI
  if (Active() && Size() > 1)
  {
    return Global().Controller;
  }
#endif
  return nullptr;
}

double Sum(double mine)
{
  double total = mine;
  if (vtkMultiProcessController* controller = Controller())
  {
    controller->AllReduce(&mine, &total, 1, vtkCommunicator::SUM_OP);
  }
  return total;
}

// Strings travel as vtkMultiProcessStream (VTK::ParallelMPI's framing).
namespace
{
std::vector<std::string> Exchange(const std::string& mine, bool everyRank)
{
  vtkMultiProcessController* controller = Controller();
  if (!controller)
  {
    return { mine };
  }
  vtkMultiProcessStream stream;
  stream << mine;
  std::vector<vtkMultiProcessStream> parts;
  if (everyRank)
  {
    controller->AllGather(stream, parts);
  }
  else
  {
    controller->Gather(stream, parts, 0);
  }
  std::vector<std::string> all(parts.size());
  for (size_t r = 0; r < parts.size(); ++r)
  {
    parts[r] >> all[r];
  }
  return all;
}
}

std::vector<std::string> Gather(const std::string& mine)
{
  return Exchange(mine, false);
}

std::string Broadcast(const std::string& fromRoot, int root)
{
  vtkMultiProcessController* controller = Controller();
  if (!controller)
  {
    return fromRoot;
  }
  vtkMultiProcessStream stream;
  stream << fromRoot;
  controller->Broadcast(stream, root);
  std::string text;
  stream >> text;
  return text;
}

void Collectively(const std::function<void()>& step, const long long* order)
{
  vtkMultiProcessController* controller = Controller();
  if (!controller)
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
  long long mine[2] = { kind, kind != NoFailure && order ? *order : 0 };
  std::vector<long long> all(2 * static_cast<size_t>(Size()));
  controller->AllGather(mine, all.data(), 2);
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
  message = Broadcast(message, first);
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
}

void OnRoot(const std::function<void()>& step)
{
  Collectively(
    [&]
    {
      if (IsRoot())
      {
        step();
      }
    });
}
}
}
