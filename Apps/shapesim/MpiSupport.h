// Running shapesim under `mpirun` (Open MPI; DESIGN "Collections": past one
// machine the work is spread over MPI ranks, never a home-made protocol).
//
// MPI is optional twice: at build time (SHAPESIM_HAVE_MPI, when CMake finds
// MPI) and at run time: MPI is initialised only when the environment says an
// MPI launcher started the process (OMPI_COMM_WORLD_SIZE, PMIX_RANK,
// PMI_RANK), so a plain `shapesim ...` never touches MPI. Without it every
// function below behaves as for a job of one rank.
//
// Under MPI, ranks other than 0 write nothing on stdout, and their stderr is
// held back: it is shown only when that rank fails on its own (a failure
// rank 0 did not report), so a job prints each message once.
//
// Failures: a step that may fail on one rank and not on another (reading
// "its" files) runs inside Collectively(): every rank then learns whether
// any rank failed, and all of them throw the same exception (type and
// message), the one a single process would have met first. So a broken file
// on rank 1 makes every rank exit 2 with that file named, instead of rank 0
// waiting forever in the next collective.
#ifndef MpiSupport_h
#define MpiSupport_h

#include <functional>
#include <string>
#include <vector>

class vtkMultiProcessController;

namespace shapesim
{
namespace mpi
{
// True when this build can use MPI.
bool Compiled();

// How many processes an MPI launcher says it started (its environment): 0
// when none started this one, -1 when one did but did not say how many.
// Defined in the executable (CommandModule.cxx), which loads the command
// module, and with it MPI, only when this is not 0.
int LauncherSize();

// Called first thing in main. Initialises MPI when an MPI launcher started
// the process. Returns false (after printing why) when the launcher started
// several processes but this build has no MPI: each would run the whole
// command and write the same files.
bool Initialize(int* argc, char*** argv);

// Called last in main with the exit code. Every rank reports its code; a
// rank that failed outside Collectively() while others still wait in a
// collective aborts the job (MPI_Abort) instead of hanging. Returns the
// largest code of all ranks, so every process exits alike.
int Finalize(int exitCode);

bool Active(); // MPI initialised, job of one or more ranks
int Rank();    // 0 without MPI
int Size();    // 1 without MPI
inline bool IsRoot()
{
  return Rank() == 0;
}

void Barrier();

// The job as a VTK controller (a vtkMPIController on MPI_COMM_WORLD) for the
// collection algorithms' SetController and the calls below; null without MPI
// or for one rank, so that they run serially.
vtkMultiProcessController* Controller();

// Every rank's string, in rank order, on rank 0; empty on the others.
std::vector<std::string> Gather(const std::string& mine);
// The sum of every rank's `mine`, on every rank (`mine` without MPI).
double Sum(double mine);
// Rank `root`'s string on every rank.
std::string Broadcast(const std::string& fromRoot, int root = 0);

// Runs `step` on this rank, then agrees on failures with every other rank:
// when any step threw, every rank throws the failure with the smallest
// `*order` (read when the step threw; e.g. the position of the input file it
// was working on, so the file named is the one a single process would have
// stopped at), ties going to the lower rank. InputError, UsageError,
// InternalError and std::bad_alloc keep their type; any other exception
// becomes an InternalError with its message. Without MPI, `step` just runs.
void Collectively(const std::function<void()>& step, const long long* order = nullptr);

// Runs `step` on rank 0 alone, in a Collectively(): the other ranks wait for
// it and fail with it, so all exit alike (what rank 0 reports and writes).
void OnRoot(const std::function<void()>& step);

}
}

#endif
