// pccc_peer.js PORT direct|routed - nodepccc, an independent PCCC-in-
// EtherNet/IP client, against drl plc --proto enip on 127.0.0.1:PORT: the
// SLC data files F8, N7 and B3 read, the set-points and the enable
// written and read back, the plant answering, and a missing file.  Direct
// (as to a MicroLogix) or routed through Unconnected Send to port 1 slot 0
// (as to a ControlLogix).  Prints "ok NAME" or "FAIL NAME: why" per check
// and "read: ..." lines with the figures; exits 0 (the shell counts).
'use strict';
const NodePCCC = require('nodepccc');
const port = Number(process.argv[2]);
const routed = process.argv[3] === 'routed';

let nfail = 0;
function check(name, ok, why) {
    if (ok) console.log('ok ' + name);
    else { nfail++; console.log('FAIL ' + name + ': ' + why); }
}
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));
const mode = routed ? 'routed' : 'direct';

const conn = new NodePCCC({ silent: true });
const connect = () => new Promise((resolve, reject) => {
    const params = { port, host: '127.0.0.1' };
    if (routed) params.routing = [0x01, 0x00, 0x01, 0x00]; // 1 word: port 1, slot 0
    conn.initiateConnection(params, (err) => (err ? reject(err) : resolve()));
});
const readAll = () => new Promise((resolve) => conn.readAllItems((bad, v) => resolve({ bad, v })));
const writeItems = (items, values) => new Promise((resolve, reject) => {
    if (conn.writeItems(items, values, (bad, which) => resolve({ bad, which })))
        reject(new Error('a write already in progress'));
});

function show(what, v) {
    const f = (x) => (typeof x === 'number' && !Number.isInteger(x) ? x.toFixed(3) : String(x));
    console.log(`read (${mode}) ${what}: ` + Object.keys(v).sort().map((k) => `${k}=${f(v[k])}`).join(' '));
}

const F = [...Array(9).keys()].map((i) => 'F8:' + i);
const N = [...Array(9).keys()].map((i) => 'N7:' + i);
const ITEMS = [...F, ...N, 'B3:0/0', 'B3:0/1', 'F8:10', 'F8:11', 'N7:10', 'N7:11'];

(async () => {
    await connect();
    check('connects (Register Session)', true);
    conn.addItems(ITEMS);
    const a = await readAll();
    await sleep(400);
    const b = await readAll();
    show('first', a.v);
    show('second', b.v);
    check('every item reads good', !a.bad && !b.bad, JSON.stringify(b.v));
    const va = a.v, vb = b.v;
    check('F8:0 time advances', vb['F8:0'] > va['F8:0'] && va['F8:0'] > 0, `${va['F8:0']} -> ${vb['F8:0']}`);
    check('N7:0 heartbeat moves', vb['N7:0'] !== va['N7:0'], `${va['N7:0']} -> ${vb['N7:0']}`);
    check('B3:0/1 ready is true', vb['B3:0/1'] === true, `${vb['B3:0/1']}`);
    check('N7:1 status says running', (vb['N7:1'] & 1) === 1, `${vb['N7:1']}`);
    check('F8:1 depth at or past the start', vb['F8:1'] >= 0.099 && vb['F8:1'] < 1000, `${vb['F8:1']}`);
    check('N7:5 is depth x 100 (a period apart at most)',
        Math.abs(vb['N7:5'] - Math.round(100 * vb['F8:1'])) <= 5, `${vb['N7:5']} ${vb['F8:1']}`);
    check('N7:4 is prot psi (a period apart at most)',
        Math.abs(vb['N7:4'] - Math.round(vb['F8:4'])) <= 5 + 0.05 * vb['F8:4'], `${vb['N7:4']} ${vb['F8:4']}`);

    // the feed first brought down (a run before this one may have left it
    // near the set-point below), so that its rise answers this write
    await writeItems(['F8:10'], [0]);
    let z = await readAll();
    for (let i = 0; i < 40 && !(z.v['F8:2'] < 200); i++) {
        await sleep(200);
        z = await readAll();
    }
    check('F8:2 feed falls with F8:10 = 0', z.v['F8:2'] < 200, `${z.v['F8:2']}`);

    // the set-points and the enable (a masked bit write), in one burst
    const w0 = z.v['N7:8'];
    const w = await writeItems(['F8:10', 'N7:11', 'B3:0/0'], [1400, 750, true]);
    check('writes F8:10, N7:11, B3:0/0', !w.bad, JSON.stringify(w.which));
    const c = await readAll();
    show('written back', c.v);
    check('F8:10 reads back', c.v['F8:10'] === 1400, `${c.v['F8:10']}`);
    check('N7:11 reads back and replaces F8:11', c.v['N7:11'] === 750 && c.v['F8:11'] === 75,
        `${c.v['N7:11']} ${c.v['F8:11']}`);
    check('B3:0/0 reads back', c.v['B3:0/0'] === true, `${c.v['B3:0/0']}`);
    await sleep(300);
    const d = await readAll();
    // judged over plant time, not wall time: a loaded or sanitised run
    // steps fewer plant seconds in the same wall time (8 s of wall at most)
    let e = await readAll();
    for (let i = 0; i < 40 && !(e.v['F8:0'] >= d.v['F8:0'] + 4); i++) {
        await sleep(200);
        e = await readAll();
    }
    show('after the writes', d.v);
    show('later', e.v);
    check('F8:7 and F8:8 echo the set-points', d.v['F8:7'] === 1400 && d.v['F8:8'] === 75,
        `${d.v['F8:7']} ${d.v['F8:8']}`);
    check('N7:1 shows the enable', (d.v['N7:1'] & 3) === 3, `${d.v['N7:1']}`);
    check('N7:8 counts the three writes', ((d.v['N7:8'] - w0) & 0xFFFF) === 3, `${w0} -> ${d.v['N7:8']}`);
    check('F8:2 feed rises toward the set-point', e.v['F8:0'] > d.v['F8:0'] &&
        e.v['F8:2'] > z.v['F8:2'] + 50 && e.v['F8:2'] < 1400 * 1.2,
        `${z.v['F8:2']} -> ${d.v['F8:2']} -> ${e.v['F8:2']} at ${d.v['F8:0']}, ${e.v['F8:0']} s`);

    // N7:10 replaces F8:10; the enable cleared
    const w2 = await writeItems(['N7:10', 'B3:0/0'], [1300, false]);
    check('writes N7:10, clears B3:0/0', !w2.bad, JSON.stringify(w2.which));
    const f = await readAll();
    check('N7:10 reads back and replaces F8:10', f.v['N7:10'] === 1300 && f.v['F8:10'] === 1300,
        `${f.v['N7:10']} ${f.v['F8:10']}`);
    check('B3:0/0 cleared', f.v['B3:0/0'] === false, `${f.v['B3:0/0']}`);

    // a read-only element refused, a file that is not there
    const w3 = await writeItems(['F8:2'], [5]);
    check('a write of F8:2 (a sensor) is refused', w3.bad, JSON.stringify(w3.which));
    conn.removeItems(); // (all: its removal of a list skips items)
    conn.addItems(['N9:0', 'N7:40']);
    const g = await readAll();
    check('N9:0 (no such file) and N7:40 (past N7) read bad', g.bad &&
        g.v['N9:0'] !== 0 && g.v['N7:40'] !== 0 && typeof g.v['N9:0'] === 'string', JSON.stringify(g.v));
    conn.dropConnection(() => {
        check('drops the connection', true);
        process.exit(0);
    });
})().catch((err) => {
    console.log('FAIL nodepccc run: ' + (err && err.stack ? err.stack.split('\n').slice(0, 3).join(' | ') : JSON.stringify(err)));
    process.exit(0);
});
