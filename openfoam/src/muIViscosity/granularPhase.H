/*---------------------------------------------------------------------------*\
  =========                 |
  \\      /  F ield         | OpenFOAM: The Open Source CFD Toolbox
   \\    /   O peration     |
    \\  /    A nd           | www.openfoam.com
     \\/     M anipulation  |
-------------------------------------------------------------------------------
    Copyright (C) 2026 pysilo developers
-------------------------------------------------------------------------------
License
    This file is part of pysilo, built on OpenFOAM.

    This is free software: you can redistribute it and/or modify it
    under the terms of the GNU General Public License as published by
    the Free Software Foundation, either version 3 of the License, or
    (at your option) any later version.

    It is distributed in the hope that it will be useful, but WITHOUT
    ANY WARRANTY; without even the implied warranty of MERCHANTABILITY or
    FITNESS FOR A PARTICULAR PURPOSE.  See the GNU General Public License
    for more details.

    You should have received a copy of the GNU General Public License
    along with OpenFOAM.  If not, see <http://www.gnu.org/licenses/>.

Namespace
    Foam::granularPhase

Description
    Where the grains form a bulk, for the models that act only there (the
    dilatancy's source, the nonlocal fluidity's diffusion): an interface
    cell's shear rate is mostly the air's.

\*---------------------------------------------------------------------------*/

#ifndef granularPhase_H
#define granularPhase_H

#include "volFields.H"

namespace Foam
{
namespace granularPhase
{

//- A cell is bulk from this volume fraction of grains up
constexpr scalar bulkAlpha = 0.5;

//- A face lies between two bulk cells where the mean of their bulk
//  indicators (0 or 1) exceeds this
constexpr scalar bothBulk = 0.75;

//- 1 in the bulk cells, 0 elsewhere
inline tmp<volScalarField> bulk(const volScalarField& alpha)
{
    return pos0(alpha - bulkAlpha);
}

} // End namespace granularPhase
} // End namespace Foam

#endif

// ************************************************************************* //
