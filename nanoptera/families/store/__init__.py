"""HDF5 store for solution families (branches of traveling waves).

The rooms of the store, each one concept:

* :mod:`.branch` -- :class:`StoredBranch`, a branch as the store holds it;
* :mod:`.meta` -- what each dataset holds: its ``long_name`` and ``units``;
* :mod:`.layout` -- the schema: groups, datasets, checksums, dimension scales;
* :mod:`.codec` -- JSON in the file (tagged arrays, branch attributes);
* :mod:`.reader` -- :func:`read_branch`, :func:`list_branches` (committed rows only);
* :mod:`.writer` -- :class:`BranchWriter` (crash-safe appends) and :func:`write_branch`;
* :mod:`.rewrite` -- atomic whole-file rewrites: :func:`repair`, :func:`compact`;
* :mod:`.convert` -- a :class:`continuation.Branch` in the store and back.

The schema, the commit protocol and the repair of a file left by a killed writer are
documented in ``docs/families.md``.
"""
from nanoptera._storefile import StoreBusyError, StoreDamagedError

from .branch import BranchExistsError, StoredBranch
from .codec import decode_json, encode_json
from .convert import branch_to_stored, load_branch, save_branch, special_row, stored_to_branch
from .layout import SCHEMA, check_branch_name
from .reader import list_branches, read_branch
from .rewrite import compact, repair
from .writer import BranchWriter, write_branch

__all__ = [
    "SCHEMA", "StoredBranch", "BranchWriter", "BranchExistsError", "write_branch",
    "read_branch", "list_branches", "repair", "compact", "branch_to_stored", "stored_to_branch",
    "save_branch", "load_branch", "encode_json", "decode_json", "special_row",
    "StoreBusyError", "StoreDamagedError", "check_branch_name",
]
