/* Faults of the machine for tests/cli/cli_machine_faults.sh, preloaded into the CLI
 * (LD_PRELOAD=libcontactfuse_fault_injection.so):
 *   CF_FAULT=eio:SUFFIX:OFFSET    read(2) of a file whose path ends with SUFFIX fails with EIO once
 *                                 OFFSET bytes of it were read: a disk error in the middle of a log
 *   CF_FAULT=grow:SUFFIX:OFFSET   the first read of it past OFFSET appends a blank line to the file
 *                                 first: a recorder still writing the log while it is read
 *   CF_FAULT=fsync:PART:N         fsync(2) of a file whose path contains PART fails with EIO after N
 *                                 such calls succeeded: a disk that cannot flush what was written
 * Every other read and fsync is the C library's. */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

typedef ssize_t (*read_function)(int, void*, size_t);
typedef int (*fsync_function)(int);

/* The path `fd` was opened by into `path`; its length, or 0. */
static size_t path_of(int fd, char* path, size_t size) {
  char link[64];
  snprintf(link, sizeof link, "/proc/self/fd/%d", fd);
  const ssize_t n = readlink(link, path, size - 1);
  if (n <= 0) return 0;
  path[n] = '\0';
  return (size_t)n;
}

static int path_ends_with(int fd, const char* suffix, char* path, size_t size) {
  const size_t n = path_of(fd, path, size), length = strlen(suffix);
  return n > 0 && n >= length && strcmp(path + n - length, suffix) == 0;
}

static int path_contains(int fd, const char* part) {
  char path[PATH_MAX];
  return path_of(fd, path, sizeof path) > 0 && strstr(path, part) != NULL;
}

int fsync(int fd) {
  static fsync_function real_fsync = NULL;
  if (real_fsync == NULL) real_fsync = (fsync_function)dlsym(RTLD_NEXT, "fsync");
  const char* spec = getenv("CF_FAULT");
  static long long flushed = 0;
  char kind[8], part[PATH_MAX];
  long long succeed = 0;
  if (spec != NULL && sscanf(spec, "%7[^:]:%4095[^:]:%lld", kind, part, &succeed) == 3 && strcmp(kind, "fsync") == 0 &&
      path_contains(fd, part) && flushed++ >= succeed) {
    errno = EIO;
    return -1;
  }
  return real_fsync(fd);
}

ssize_t read(int fd, void* buffer, size_t count) {
  static read_function real_read = NULL;
  static int grown = 0;
  if (real_read == NULL) real_read = (read_function)dlsym(RTLD_NEXT, "read");
  const char* spec = getenv("CF_FAULT");
  char kind[8], suffix[PATH_MAX], path[PATH_MAX];
  long long offset = 0;
  if (spec != NULL && sscanf(spec, "%7[^:]:%4095[^:]:%lld", kind, suffix, &offset) == 3 &&
      path_ends_with(fd, suffix, path, sizeof path)) {
    const off_t at = lseek(fd, 0, SEEK_CUR);
    if (strcmp(kind, "eio") == 0 && at >= 0) {
      if (at >= offset) {
        errno = EIO;
        return -1;
      }
      if ((long long)(at + (off_t)count) > offset) count = (size_t)(offset - at);
    } else if (strcmp(kind, "grow") == 0 && at >= offset && !grown) {
      grown = 1;
      const int out = open(path, O_WRONLY | O_APPEND | O_CLOEXEC);
      if (out >= 0) {
        if (write(out, "\n", 1) != 1) perror("fault_injection: grow");
        close(out);
      }
    }
  }
  return real_read(fd, buffer, count);
}
