// strapcal host — digests of files already read (issue 30: the fit's provenance read its input a
// second time to hash it). Once keep_read_digests(true), a reader that holds a whole file's
// bytes passes them to note_read_digest with the file's fstat taken before the read;
// sha256_file_hex (io/files.hpp) then answers from the note while the file's device, inode, size
// and modification time are those of the read, and reads the file again otherwise. Off by
// default: hashing costs what it costs, and only a command that hashes its inputs turns it on.
// One thread: the notes are not locked (`strapcal fit` turns them on; `batch` runs a process
// per session).
#pragma once

#include <sys/stat.h>

#include <cstddef>
#include <string>

namespace sc {

void keep_read_digests(bool on);
void note_read_digest(const std::string &path, const struct stat &before_read, const void *data,
                      std::size_t size);

}  // namespace sc
