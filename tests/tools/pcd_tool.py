# SPDX-License-Identifier: BSD-3-Clause
"""What the tool tests read from PCD files (Debian's python3, struct only): imported by the
case scripts' inline helpers."""
import struct, sys

PCD_TYPES = {('F', 4): 'f', ('F', 8): 'd', ('U', 1): 'B', ('U', 2): 'H', ('U', 4): 'I',
             ('I', 1): 'b', ('I', 2): 'h', ('I', 4): 'i'}

def die(msg):
    print('error=' + msg.replace(' ', '_'))
    sys.exit(1)

def emit(pairs):
    print(' '.join('%s=%s' % kv for kv in pairs))

def load_pcd(path):
    """(field names, list of value tuples) of a PCD file, ascii or binary; the '_' padding that
    PCL writes for aligned point types is dropped."""
    blob = open(path, 'rb').read()
    header, pos = {}, 0
    while 'DATA' not in header:
        end = blob.find(b'\n', pos)
        if end < 0:
            die(path + ' has no DATA line')
        words = blob[pos:end].decode('ascii').split()
        pos = end + 1
        if words and not words[0].startswith('#'):
            header[words[0]] = words[1:]
    names = header['FIELDS']
    counts = [int(c) for c in header.get('COUNT', ['1'] * len(names))]
    if not (len(names) == len(header['SIZE']) == len(header['TYPE']) == len(counts)):
        die(path + ' FIELDS SIZE TYPE COUNT disagree')
    keep, at = [], 0  # (name, index of its value in a record)
    for name, count in zip(names, counts):
        if name != '_':
            if count != 1:
                die('%s: field %s has COUNT %d' % (path, name, count))
            keep.append((name, at))
        at += count
    points = int(header['POINTS'][0])
    if header['DATA'] == ['ascii']:
        rows = [line.split() for line in blob[pos:].decode('ascii').splitlines() if line.strip()]
        records = [tuple(float(v) for v in row) for row in rows]
    elif header['DATA'] == ['binary']:
        fmt = '<' + ''.join(PCD_TYPES[(t, int(s))] * c for t, s, c in zip(header['TYPE'], header['SIZE'], counts))
        step = struct.calcsize(fmt)
        data = blob[pos:]
        # PCL may leave zero padding after the records; anything else is an error.
        if len(data) < points * step or data[points * step:].strip(b'\0'):
            die('%s has %d data bytes for %d points of %d bytes' % (path, len(data), points, step))
        records = [struct.unpack_from(fmt, data, i * step) for i in range(points)]
    else:
        die(path + ' is neither an ascii nor a binary PCD')
    if len(records) != points or any(len(r) != at for r in records):
        die('%s announces %d points of %d values and holds something else' % (path, points, at))
    return [n for n, _ in keep], [tuple(r[i] for _, i in keep) for r in records]

def column(names, records, name):
    if name not in names:
        die('no field ' + name)
    i = names.index(name)
    return [r[i] for r in records]

def xyz_prefix(whole, part):
    """Are PART's x y z exactly the first points of WHOLE's?"""
    nw, rw = load_pcd(whole)
    np_, rp = load_pcd(part)
    xyz_w = list(zip(*(column(nw, rw, c) for c in 'xyz')))
    xyz_p = list(zip(*(column(np_, rp, c) for c in 'xyz')))
    same = len(xyz_p) <= len(xyz_w) and xyz_p == xyz_w[:len(xyz_p)]
    emit([('points', len(xyz_p)), ('whole', len(xyz_w)), ('prefix', int(same))])
