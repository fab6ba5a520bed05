/** The character's colour schemes (vertex colours of the body and head geometry). */
export interface Palette {
  skin: number;
  hair: number;
  shirt: number;
  shirtTrim: number;
  trousers: number;
  shoes: number;
  iris: number;
  emblem: number;
}

export const PALETTES: Record<'teal' | 'plum', Palette> = {
  teal: {
    skin: 0xf3c6a2,
    hair: 0x5a3726,
    shirt: 0x22a99a,
    shirtTrim: 0xe9f7f3,
    trousers: 0x34406e,
    shoes: 0xe4573d,
    iris: 0x4d7fb8,
    emblem: 0xffc93c,
  },
  plum: {
    skin: 0xd9a27c,
    hair: 0x1f1a24,
    shirt: 0x8a4fb0,
    shirtTrim: 0xf4ecf8,
    trousers: 0x2f3a3a,
    shoes: 0x2b8fd6,
    iris: 0x6a4424,
    emblem: 0x7ee0c3,
  },
};
