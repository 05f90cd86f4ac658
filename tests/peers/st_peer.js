// st_peer.js PORT connected|unconnected - st-ethernet-ip, an independent
// EtherNet/IP client, against drl plc --proto enip on 127.0.0.1:PORT: the
// Logix tags read (one by one and as one Multiple Service Packet), the
// set-points and the enable written and read back, the plant answering,
// and the errors.  Prints "ok NAME" or "FAIL NAME: why" per check, and
// "read: ..." lines with the figures; exits 0 (the shell counts).
'use strict';
const port = Number(process.argv[2]);
const connected = process.argv[3] !== 'unconnected';
// the library dials 44818 alone; its one setting, taken at connect time
require('st-ethernet-ip/dist/config').EIP_PORT = port;
const { Controller, Tag, TagGroup, EthernetIP } = require('st-ethernet-ip');
const { REAL, DINT, INT, BOOL } = EthernetIP.CIP.DataTypes.Types;

let nfail = 0;
function check(name, ok, why) {
    if (ok) console.log('ok ' + name);
    else { nfail++; console.log('FAIL ' + name + ': ' + why); }
}
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

const READ = { T: REAL, Depth: REAL, Feed: REAL, Rpm: REAL, Prot: REAL, Rop: REAL, Rn: REAL,
    FeedSpEcho: REAL, RpmSpEcho: REAL, Heartbeat: DINT, Status: INT, Ready: BOOL,
    FeedPsi: INT, RpmX10: INT, WriteCount: DINT };
const WRITE = { FeedSp: REAL, RpmSp: REAL, FeedSpPsi: INT, RpmSpX10: INT, Enable: BOOL };

async function readAll(plc, names) {
    const v = {};
    for (const n of names) {
        const t = new Tag(n);
        await plc.readTag(t);
        v[n] = t.value;
        check(`${n} reads as its type`, t.type === CIP_NAME[READ[n] || WRITE[n]], `${t.type}`);
    }
    return v;
}
const CIP_NAME = { [REAL]: 'REAL', [DINT]: 'DINT', [INT]: 'INT', [BOOL]: 'BOOL' };

async function write(plc, name, type, value) {
    const t = new Tag(name, null, type);
    t.value = value;
    await plc.writeTag(t);
}

async function expectError(name, fn, status, ext) {
    try {
        await fn();
        check(name, false, 'no error');
    } catch (e) {
        const g = e && e.generalStatusCode, x = e && e.extendedStatus;
        check(name, g === status && (ext === undefined || (x && x[0] === ext)),
            `status ${g} [${x}], expected ${status}` + (ext === undefined ? '' : ` [${ext}]`));
    }
}

function show(what, v) {
    const f = (x) => (typeof x === 'number' && !Number.isInteger(x) ? x.toFixed(3) : String(x));
    console.log(`read (${connected ? 'connected' : 'unconnected'}) ${what}: ` +
        Object.keys(v).map((k) => `${k}=${f(v[k])}`).join(' '));
}

(async () => {
    const plc = new Controller(connected);
    plc.timeout_sp = 5000;
    // the whole connect sequence: Register Session, Forward Open (when
    // connected), Get Attribute All on the Identity, the tag list
    await plc.connect('127.0.0.1', 0);
    check('connects', true);
    const p = plc.properties;
    check('identity names drl plc', /drl plc/.test(p.name || ''), p.name);
    check('identity reads run mode, no fault', p.run === true && p.faulted === false,
        JSON.stringify({ run: p.run, faulted: p.faulted }));
    const listed = {};
    for (const t of plc.tagList) listed[t.name] = t.type.typeName;
    const want = Object.assign({}, READ, WRITE);
    check('tag list holds every tag of the map, typed',
        Object.keys(want).every((n) => listed[n] === CIP_NAME[want[n]]) &&
        Object.keys(listed).length === Object.keys(want).length, JSON.stringify(listed));

    // every read tag, twice, a plant moment apart
    const a = await readAll(plc, Object.keys(READ));
    await sleep(400);
    const b = await readAll(plc, Object.keys(READ));
    show('first', a);
    show('second', b);
    check('time advances', b.T > a.T && a.T > 0, `${a.T} -> ${b.T}`);
    check('heartbeat moves', b.Heartbeat > a.Heartbeat, `${a.Heartbeat} -> ${b.Heartbeat}`);
    check('Ready is true', a.Ready === true && b.Ready === true, `${a.Ready} ${b.Ready}`);
    check('Status says running', (b.Status & 1) === 1, `${b.Status}`);
    check('depth at or past the start', b.Depth >= 0.099 && b.Depth < 1000, `${b.Depth}`);
    check('FeedPsi is Feed rounded (one period apart at most)',
        Math.abs(b.FeedPsi - Math.round(b.Feed)) <= 2 + Math.abs(b.Feed) * 0.05, `${b.FeedPsi} ${b.Feed}`);

    // the same tags as one Multiple Service Packet
    const g = new TagGroup();
    for (const n of Object.keys(READ)) g.add(new Tag(n));
    await plc.readTagGroup(g);
    const gv = {};
    g.forEach((t) => { gv[t.name] = t.value; });
    show('as a group', gv);
    check('group read: heartbeat on, time on', gv.Heartbeat >= b.Heartbeat && gv.T >= b.T,
        `${gv.Heartbeat} ${gv.T}`);
    // (one packet, one period: the heartbeat counts the 10 ms periods of T)
    check('group read: Heartbeat is T / 10 ms', Math.abs(gv.Heartbeat * 0.01 - gv.T) < 0.002,
        `${gv.Heartbeat} beats at ${gv.T} s`);
    check('group read: one period for all (FeedPsi from Feed)',
        Math.abs(gv.FeedPsi - Math.round(gv.Feed)) <= 1 || gv.FeedPsi === 32767, `${gv.FeedPsi} ${gv.Feed}`);

    // the feed first brought down (a run before this one may have left it
    // near the set-point below), so that its rise answers this write
    await write(plc, 'FeedSp', REAL, 0);
    let z = await readAll(plc, ['Feed', 'WriteCount']);
    for (let i = 0; i < 40 && !(z.Feed < 200); i++) {
        await sleep(200);
        z = await readAll(plc, ['Feed', 'WriteCount']);
    }
    check('Feed falls with FeedSp = 0', z.Feed < 200, `${z.Feed}`);

    // set-points and enable written, read back, and the plant answering
    const w0 = z.WriteCount;
    await write(plc, 'FeedSp', REAL, 1500);
    await write(plc, 'RpmSp', REAL, 80);
    await write(plc, 'Enable', BOOL, true);
    const back = await readAll(plc, ['FeedSp', 'RpmSp', 'Enable']);
    show('written back', back);
    check('FeedSp reads back', back.FeedSp === 1500, `${back.FeedSp}`);
    check('RpmSp reads back', back.RpmSp === 80, `${back.RpmSp}`);
    check('Enable reads back', back.Enable === true, `${back.Enable}`);
    await sleep(300);
    const c = await readAll(plc, ['FeedSpEcho', 'RpmSpEcho', 'Status', 'WriteCount', 'Feed', 'T']);
    // judged over plant time, not wall time: a loaded or sanitised run
    // steps fewer plant seconds in the same wall time (8 s of wall at most)
    let d = await readAll(plc, ['Feed', 'Rpm', 'T']);
    for (let i = 0; i < 40 && !(d.T >= c.T + 4); i++) {
        await sleep(200);
        d = await readAll(plc, ['Feed', 'Rpm', 'T']);
    }
    show('after the writes', c);
    show('later', d);
    check('echo tags follow the set-points', c.FeedSpEcho === 1500 && c.RpmSpEcho === 80,
        `${c.FeedSpEcho} ${c.RpmSpEcho}`);
    check('Status shows the enable', (c.Status & 3) === 3, `${c.Status}`);
    check('WriteCount counts the three writes', c.WriteCount - w0 === 3, `${w0} -> ${c.WriteCount}`);
    check('Feed rises toward the set-point', d.T > c.T && d.Feed > z.Feed + 50 &&
        d.Feed < 1500 * 1.2, `${z.Feed} -> ${c.Feed} -> ${d.Feed} at ${c.T}, ${d.T} s`);
    check('Rpm rises toward the set-point', d.Rpm > 1 && d.Rpm < 80 * 1.2, `${d.Rpm}`);

    // the INT set-points replace the REAL ones
    await write(plc, 'FeedSpPsi', INT, 1200);
    await write(plc, 'RpmSpX10', INT, 700);
    const e = await readAll(plc, ['FeedSp', 'RpmSp', 'FeedSpPsi', 'RpmSpX10']);
    show('INT set-points', e);
    check('FeedSpPsi replaces FeedSp', e.FeedSp === 1200 && e.FeedSpPsi === 1200, JSON.stringify(e));
    check('RpmSpX10 replaces RpmSp', e.RpmSp === 70 && e.RpmSpX10 === 700, JSON.stringify(e));
    await write(plc, 'Enable', BOOL, false);
    const f = await readAll(plc, ['Enable']);
    check('Enable cleared', f.Enable === false, `${f.Enable}`);

    // the errors: a missing tag, a read-only one, a wrong type
    await expectError('a missing tag: path segment error (0x04)',
        () => plc.readTag(new Tag('NoSuchTag')), 0x04);
    await expectError('a read-only tag: privilege violation (0x0F)',
        () => write(plc, 'Feed', REAL, 1), 0x0F);
    await expectError('a wrong type: 0xFF, extended 0x2107',
        () => write(plc, 'FeedSp', DINT, 5), 0xFF, 0x2107);
    const g2 = await readAll(plc, ['FeedSp']);
    check('a refused write changes nothing', g2.FeedSp === 1200, `${g2.FeedSp}`);

    await plc.disconnect();
    check('disconnects', true);
    // (the library leaves timers behind it: done is done)
    process.exit(0);
})().catch((err) => {
    console.log('FAIL st-ethernet-ip run: ' + (err && err.stack ? err.stack.split('\n')[0] : JSON.stringify(err)));
    process.exit(0);
});
