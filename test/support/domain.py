"""
One lock per ROS domain id, shared by the tests and the benchmarks of this repository.

A process that uses DDS holds an exclusive fcntl lock on ``/tmp/rot_convert_domain_<id>.lock``
for as long as it uses domain ``<id>``, so parallel test runs, benchmarks and other checkouts
on the same machine never share a domain. No imports beyond the standard library, so the
benchmark scripts can use it too.
"""

import errno
import fcntl
import random
from typing import Optional, Sequence

#: Valid ROS domain ids for Fast DDS default ports are 0..101; 0 is left to the user.
DOMAIN_IDS = range(1, 102)

#: The lock file of a domain id.
LOCK_TEMPLATE = '/tmp/rot_convert_domain_{}.lock'


class DomainLock:
    """Hold an exclusive fcntl lock on the lock file of one free ROS domain id."""

    def __init__(self, ids: Sequence[int] = DOMAIN_IDS, preferred: Optional[int] = None) -> None:
        self.domain_id: Optional[int] = None
        self._file = None
        candidates = list(ids)
        random.shuffle(candidates)
        if preferred is not None:
            candidates.insert(0, preferred)
        for domain_id in candidates:
            handle = open(LOCK_TEMPLATE.format(domain_id), 'a+')
            try:
                fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError as error:
                handle.close()
                if error.errno in (errno.EAGAIN, errno.EACCES):
                    continue
                raise
            self.domain_id, self._file = domain_id, handle
            return
        raise RuntimeError(f'no free ROS domain id in {ids}')

    def release(self) -> None:
        """Release the lock."""
        if self._file is not None:
            fcntl.flock(self._file, fcntl.LOCK_UN)
            self._file.close()
            self._file = None
